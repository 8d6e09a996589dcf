"""Run a sweep's tasks on Dask distributed and collect one record per task.

Default: a LocalCluster of worker processes (the runs are CPU-bound numpy holding the GIL, so
threads would not help), one thread each, one worker per core, scheduler bound to 127.0.0.1,
dashboard off unless asked for (then on a free port). Given a scheduler address, the same tasks
go to that cluster; its workers need swarmgcs installed (tasks carry validated scenarios, so the
workers need no scenario files). Dask's nanny sets OMP/MKL/OPENBLAS_NUM_THREADS=1 in workers.
A future that fails outside the run (worker killed, task lost) becomes a failed record too.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from gcs.experiments.plan import RunTask
from gcs.experiments.worker import RunRecord, execute_run, failed_record

if TYPE_CHECKING:
    from distributed import Client

log = logging.getLogger("swarmgcs.experiment")


@dataclass(frozen=True)
class ClusterInfo:
    """Where the runs went."""

    scheduler: str
    kind: str  # "local" (a LocalCluster started here) or "remote"
    workers: int
    dashboard: str | None


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def dask_client(
    scheduler: str | None = None,
    n_workers: int | None = None,
    dashboard: bool = False,
    children: bool = False,
) -> Iterator[tuple[Client, ClusterInfo]]:
    """A connected Client and what it is connected to; a local cluster is closed after.

    children: the runs start processes of their own (a MAVLink run's planner process), which
    a daemonic worker process may not: the LocalCluster's workers are then not daemons (a
    remote cluster's workers need the same, `distributed.worker.daemon: false`).
    """
    import dask
    from dask.distributed import Client, LocalCluster

    # distributed logs every connection at INFO; keep it to warnings unless debugging.
    level = logging.getLogger().getEffectiveLevel()
    logging.getLogger("distributed").setLevel(
        max(logging.WARNING, level) if level > logging.DEBUG else level
    )
    with contextlib.ExitStack() as stack:
        if scheduler:
            client = stack.enter_context(Client(scheduler, timeout="30s"))
            info = client.scheduler_info()
            dash = client.dashboard_link if "dashboard" in info.get("services", {}) else None
            yield client, ClusterInfo(scheduler, "remote", len(info.get("workers", {})), dash)
            return
        workers = n_workers or default_workers()
        if children:
            stack.enter_context(dask.config.set({"distributed.worker.daemon": False}))
        cluster = stack.enter_context(
            LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                # the scheduler's HTTP server starts even without the dashboard (on :8787, every
                # interface, by default): keep it on a free loopback port either way
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.ERROR,
            )
        )
        client = stack.enter_context(Client(cluster))
        dash = client.dashboard_link if dashboard else None
        yield client, ClusterInfo(cluster.scheduler_address, "local", workers, dash)


class Progress:
    """A tqdm bar on a terminal, one plain line per finished run otherwise (logs, CI)."""

    def __init__(self, total: int, label: Callable[[RunRecord], str], desc: str) -> None:
        self.total = total
        self.done = 0
        self.failed = 0
        self.label = label
        self.t0 = time.monotonic()
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(
                total=total, unit="run", desc=desc, file=sys.stderr, postfix={"failed": 0}
            )

    def update(self, rec: RunRecord) -> None:
        """Count one finished run."""
        self.done += 1
        self.failed += 0 if rec.ok else 1
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, refresh=False)
            return
        status = "ok" if rec.ok else f"FAILED: {rec.error}"
        print(
            f"[{self.done}/{self.total}] {self.label(rec)} seed {rec.seed}: {status} "
            f"({rec.wall_s:.1f} s; {time.monotonic() - self.t0:.0f} s elapsed)",
            file=sys.stderr,
            flush=True,
        )

    def close(self) -> None:
        """Finish the bar."""
        if self.bar is not None:
            self.bar.close()


def run_tasks(
    client: Client, tasks: Sequence[RunTask], progress: Progress | None = None
) -> list[RunRecord]:
    """Submit every task, gather as they finish; records come back in task order."""
    from dask.distributed import as_completed

    token = uuid.uuid4().hex[:8]
    futures = {}
    for task in tasks:
        key = f"swarmgcs-run-{token}-c{task.config_index}-r{task.run_index}"
        fut = client.submit(execute_run, task, key=key, pure=False, retries=0)
        futures[fut.key] = (fut, task)
    records: dict[object, RunRecord] = {}  # by Dask key (str here, typed wider by Dask)
    try:
        for fut in as_completed([f for f, _ in futures.values()]):
            task = futures[fut.key][1]
            try:
                rec = fut.result()
            except Exception as exc:  # the worker died or the task was lost
                log.warning("run %s lost: %s", fut.key, exc)
                rec = failed_record(task, exc)
            records[str(fut.key)] = rec
            if progress is not None:
                progress.update(rec)
            fut.release()
    finally:
        pending = [f for f, _ in futures.values() if f.key not in records]
        if pending:
            client.cancel(pending)
        if progress is not None:
            progress.close()
    return [records[str(key)] for key in futures]

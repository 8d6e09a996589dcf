"""What a Dask worker does for one run: a direct-engine mission, reduced to a flat metric row.

The run is a black box (scenario + seed -> summary). Any exception it raises becomes a failed
record carrying the exception text and where it was raised, so one bad run never ends a sweep.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from dataclasses import dataclass, field, replace

from gcs.experiments.metrics import Scalar, run_metrics
from gcs.experiments.plan import RunTask


@dataclass(frozen=True)
class RunRecord:
    """The outcome of one run; `error` is empty when it succeeded."""

    config_index: int
    run_index: int
    seed: int
    metrics: dict[str, Scalar] = field(default_factory=dict)
    error: str = ""
    wall_s: float = 0.0
    worker: str = ""

    @property
    def ok(self) -> bool:
        """Whether the run finished and produced a summary."""
        return not self.error


def describe_error(exc: BaseException) -> str:
    """One line: `Type: message (at file.py:line in function)` of the innermost frame."""
    text = " ".join(str(exc).split()) or "(no message)"
    where = ""
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        f = frames[-1]
        where = f" (at {os.path.basename(f.filename)}:{f.lineno} in {f.name})"
    return f"{type(exc).__name__}: {text}{where}"


def failed_record(task: RunTask, exc: BaseException, wall_s: float = 0.0) -> RunRecord:
    """The record of a run that raised (on the worker) or was lost (worker died)."""
    return RunRecord(
        task.config_index, task.run_index, task.seed, error=describe_error(exc), wall_s=wall_s
    )


def execute_run(task: RunTask) -> RunRecord:
    """Run one direct-engine mission; never raises for a failing run."""
    from gcs.engines.run import run_direct

    worker = f"{socket.gethostname()}:{os.getpid()}"
    t0 = time.perf_counter()
    try:
        summary, _series, extra = run_direct(task.scenario)
        metrics = run_metrics(summary, extra, task.scenario.duration_s)
    except Exception as exc:
        return replace(failed_record(task, exc, time.perf_counter() - t0), worker=worker)
    return RunRecord(
        task.config_index,
        task.run_index,
        task.seed,
        metrics,
        "",
        time.perf_counter() - t0,
        worker,
    )

"""What a Dask worker does for one run: a mission on the task's engine, reduced to a flat
metric row plus a few decimated curves (for the interval bands of the report's figures).

The run is a black box (scenario + seed -> summary). Any exception it raises becomes a failed
record carrying the exception text and where it was raised, so one bad run never ends a sweep.
A MAVLink run is a fleet process plus a control center (with its planner process) on
127.0.0.1 with ports the OS picks, so several workers never collide; a worker runs one task
at a time (threads_per_worker=1).
"""

from __future__ import annotations

import asyncio
import os
import socket
import time
import traceback
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from gcs.experiments.metrics import Scalar, run_curves, run_metrics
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
    curves: dict[str, list[float | None]] = field(default_factory=dict)
    results: str = ""  # results.json of a kept run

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


def _run(task: RunTask) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    from gcs.engines.run import run_direct, run_mavlink

    if task.engine == "mavlink":
        if not task.source:
            raise ValueError("a MAVLink run needs the scenario file (task.source)")
        out = Path(task.out_dir or ".")
        out.mkdir(parents=True, exist_ok=True)
        return asyncio.run(run_mavlink(task.scenario, Path(task.source), task.overrides, out))
    if task.engine != "direct":
        raise ValueError(f"engine: expected 'direct' or 'mavlink', got {task.engine!r}")
    return run_direct(task.scenario, task.flight, task.snapshots_s)


def execute_run(task: RunTask) -> RunRecord:
    """Run one mission; never raises for a failing run."""
    from gcs.engines.results import write_results

    worker = f"{socket.gethostname()}:{os.getpid()}"
    t0 = time.perf_counter()
    try:
        summary, series, extra = _run(task)
        metrics = run_metrics(summary, extra, task.scenario.duration_s)
        curves = run_curves(series, task.scenario.mission)
        results = ""
        if task.keep:
            path = write_results(
                task.out_dir,
                task.scenario.name,
                task.seed,
                task.engine,
                summary,
                series,
                extra,
            )
            results = str(path)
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
        curves,
        results,
    )

"""A Monte Carlo sweep of direct-engine runs on Dask distributed (`swarmgcs experiment`).

The cartesian product of the varied values, the same derived seeds for every configuration,
each run a direct-engine mission on a Dask worker (a LocalCluster of processes here by default).
DIR gets runs.csv, summary.csv, summary.md, comparison.png and experiment.json (what ran where:
plan, seeds, cluster, per-run wall time and worker). A failing run is a row with its error, not
the end of the sweep.
"""

from __future__ import annotations

import json
import logging
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.config import ScenarioError
from gcs.config.loader import available_scenarios, resolve_scenario_path
from gcs.experiments.cluster import (
    ClusterInfo,
    Progress,
    dask_client,
    default_workers,
    run_tasks,
)
from gcs.experiments.plan import SweepPlan
from gcs.experiments.spec import (
    EXPERIMENT_DIR,
    ExperimentSpec,
    available_experiments,
    format_value,
    is_experiment_file,
    load_experiment,
    parse_vary,
    spec_from_dict,
    with_cli_options,
)
from gcs.experiments.stats import MetricSummary, summarize_sweep
from gcs.experiments.tables import (
    sorted_records,
    write_runs_csv,
    write_summary_csv,
    write_summary_md,
)
from gcs.experiments.worker import RunRecord

log = logging.getLogger("swarmgcs.experiment")


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep produced."""

    plan: SweepPlan
    records: list[RunRecord]
    summaries: list[MetricSummary]
    cluster: ClusterInfo
    files: dict[str, Path] = field(default_factory=dict)
    wall_s: float = 0.0

    @property
    def failed(self) -> list[RunRecord]:
        """Runs that raised or were lost."""
        return [r for r in self.records if not r.ok]


def resolve_spec(
    target: str,
    runs: int | None = None,
    vary: Sequence[str] = (),
    overrides: Sequence[str] = (),
    seed: int | None = None,
    duration_s: float | None = None,
    metrics: Sequence[str] = (),
) -> ExperimentSpec:
    """An experiment definition or a scenario, with the command-line options applied."""
    text = str(target)
    path = Path(text).expanduser()
    pathlike = path.suffix == ".toml" or "/" in text or path.exists()
    if pathlike:
        if not path.is_file():
            raise ScenarioError(text, "<file>", text, "no such file")
        spec = (
            load_experiment(path)
            if is_experiment_file(path)
            else spec_from_dict({"name": path.stem, "scenario": str(path)}, text)
        )
    elif resolve_scenario_path(text).is_file():
        spec = spec_from_dict({"name": text, "scenario": text}, text)
    elif (EXPERIMENT_DIR / f"{text}.toml").is_file():
        spec = load_experiment(text)
    else:
        known = ", ".join(available_scenarios() + available_experiments()) or "none"
        raise ScenarioError(
            text, "<file>", text, f"no such scenario or experiment (known: {known})"
        )
    extra = list(overrides)
    if duration_s is not None:
        extra.append(f"duration_s={float(duration_s)!r}")
    spec = with_cli_options(spec, runs, [parse_vary(v) for v in vary], extra, metrics)
    if seed is not None:
        spec = spec.model_copy(update={"seed": int(seed)})
    return spec


def run_sweep(
    plan: SweepPlan,
    out_dir: Path,
    scheduler: str | None = None,
    n_workers: int | None = None,
    dashboard: bool = False,
    plots: bool = True,
) -> SweepOutcome:
    """Run every task of the plan on Dask and write the tables (and the figure)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    labels = {c.index: c.label for c in plan.configurations}
    if scheduler and n_workers:
        log.warning("--workers applies to a LocalCluster; %s has its own workers", scheduler)
    workers = None if scheduler else min(n_workers or default_workers(), len(plan.tasks))
    with dask_client(scheduler, workers, dashboard) as (client, info):
        if info.dashboard:
            print(f"dask dashboard: {info.dashboard}", file=sys.stderr, flush=True)
        log.info(
            "%d runs on %s (%s, %d workers)",
            len(plan.tasks),
            info.scheduler,
            info.kind,
            info.workers,
        )
        progress = Progress(len(plan.tasks), lambda r: labels[r.config_index], plan.spec.name)
        records = run_tasks(client, plan.tasks, progress)
    records = sorted_records(records)
    ok_rows = [
        [r.metrics for r in records if r.ok and r.config_index == c.index]
        for c in plan.configurations
    ]
    n_runs = [sum(1 for r in records if r.config_index == c.index) for c in plan.configurations]
    summaries = summarize_sweep(ok_rows, n_runs)
    files = {
        "runs": write_runs_csv(out_dir / "runs.csv", plan, records),
        "summary": write_summary_csv(out_dir / "summary.csv", plan, summaries),
        "markdown": write_summary_md(out_dir / "summary.md", plan, summaries, records),
    }
    if plots:
        from gcs.experiments.plots import write_comparison_plot

        fig = write_comparison_plot(out_dir / "comparison.png", plan, summaries, ok_rows)
        if fig is not None:
            files["plot"] = fig
    wall = time.monotonic() - t0
    files["manifest"] = _write_manifest(out_dir / "experiment.json", plan, records, info, wall)
    return SweepOutcome(plan, records, summaries, info, files, wall)


def _write_manifest(
    path: Path, plan: SweepPlan, records: Sequence[RunRecord], info: ClusterInfo, wall_s: float
) -> Path:
    """experiment.json: the plan as run, the cluster, and per-run timing (not in runs.csv,
    which holds only what the seed determines plus the planners' compute-time keys)."""
    spec = plan.spec
    doc: dict[str, Any] = {
        "experiment": spec.model_dump(),
        "scenario_path": str(plan.scenario_path),
        "mission": plan.mission,
        "engine": "direct",
        "base_seed": plan.base_seed,
        "seeds": plan.seeds,
        "configurations": [
            {
                "index": c.index,
                "label": c.label,
                "values": {k: format_value(v) for k, v in c.values},
            }
            for c in plan.configurations
        ],
        "metrics": plan.metrics,
        "cluster": {"scheduler": info.scheduler, "kind": info.kind, "workers": info.workers},
        "wall_s": wall_s,
        "runs": [
            {
                "config": r.config_index,
                "run": r.run_index,
                "seed": r.seed,
                "status": "ok" if r.ok else "error",
                "worker": r.worker,
                "wall_s": r.wall_s,
            }
            for r in records
        ],
    }
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")
    return path



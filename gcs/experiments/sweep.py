"""A Monte Carlo sweep on Dask distributed (`swarmgcs experiment`).

The cartesian product of the factors and varied values, the same seeds (from the definition's
split) for every configuration, each run a mission on a Dask worker (a LocalCluster of
processes here by default) on the direct or the MAVLink engine. DIR gets runs.csv,
summary.csv, paired.csv, summary.md, curves.json (decimated per-run curves), comparison.png,
runs/ (results.json of the kept runs, a MAVLink run's logs) and experiment.json (what ran
where: plan, seeds and split, code version, CPU, cluster, per-run wall time and worker). A
failing run is a row with its error, not the end of the sweep; `swarmgcs report DIR` turns
DIR into one HTML page.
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
from gcs.experiments.cli_options import parse_vary, with_cli_options
from gcs.experiments.cluster import (
    ClusterInfo,
    Progress,
    dask_client,
    default_workers,
    run_tasks,
)
from gcs.experiments.markdown import write_summary_md
from gcs.experiments.plan import SweepPlan, baseline_pairs
from gcs.experiments.provenance import provenance
from gcs.experiments.seeds import SeedSplit
from gcs.experiments.spec import (
    EXPERIMENT_DIR,
    ExperimentSpec,
    available_experiments,
    format_value,
    is_experiment_file,
    load_experiment,
    spec_from_dict,
)
from gcs.experiments.stats import (
    MetricSummary,
    PairedDifference,
    paired_differences,
    summarize_sweep,
    sweep_keys,
)
from gcs.experiments.tables import (
    sorted_records,
    write_paired_csv,
    write_runs_csv,
    write_summary_csv,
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
    diffs: list[PairedDifference] = field(default_factory=list)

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
    seeds: SeedSplit | None = None,
    only: Sequence[str] = (),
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
    if seed is not None:
        if seeds not in (None, "base"):
            raise ScenarioError("--seed", "seed", seed, f"--seed needs the base split, not {seeds}")
        seeds = "base"
    spec = with_cli_options(spec, runs, [parse_vary(v) for v in vary], extra, metrics, seeds, only)
    if seed is not None:
        spec = spec.model_copy(update={"seed": int(seed)})
    return spec


def horizons(plan: SweepPlan) -> list[float]:
    """Each configuration's mission duration (the censoring time of its events)."""
    out = {t.config_index: float(t.scenario.duration_s) for t in plan.tasks}
    return [out[c.index] for c in plan.configurations]


def analyse(
    plan: SweepPlan, records: Sequence[RunRecord]
) -> tuple[list[MetricSummary], list[PairedDifference]]:
    """Per-configuration statistics and the paired differences against the baseline."""
    records = sorted_records(records)
    rows: list[list[dict[str, Any] | None]] = [
        [None] * len(plan.seeds) for _ in plan.configurations
    ]
    for r in records:
        rows[r.config_index][r.run_index] = dict(r.metrics) if r.ok else None
    ok_rows = [[x for x in rs if x is not None] for rs in rows]
    n_runs = [len(rs) for rs in rows]
    hz = horizons(plan)
    summaries = summarize_sweep(ok_rows, n_runs, horizons_s=hz)
    keys = sweep_keys(x for rs in ok_rows for x in rs)
    diffs = paired_differences(rows, baseline_pairs(plan.spec, plan.configurations), keys, hz)
    return summaries, diffs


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
    wanted = n_workers or plan.spec.workers or default_workers()
    workers = None if scheduler else min(wanted, len(plan.tasks))
    # a MAVLink run starts a planner process: the worker must not be a daemon process
    nanny_children = plan.spec.engine == "mavlink"
    with dask_client(scheduler, workers, dashboard, nanny_children) as (client, info):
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
    summaries, diffs = analyse(plan, records)
    files = write_outputs(plan, records, summaries, diffs, out_dir, plots)
    wall = time.monotonic() - t0
    files["manifest"] = _write_manifest(out_dir / "experiment.json", plan, records, info, wall)
    return SweepOutcome(plan, records, summaries, info, files, wall, diffs)


def write_outputs(
    plan: SweepPlan,
    records: Sequence[RunRecord],
    summaries: Sequence[MetricSummary],
    diffs: Sequence[PairedDifference],
    out_dir: Path,
    plots: bool = True,
) -> dict[str, Path]:
    """The tables, the per-run curves and the comparison figure."""
    files = {
        "runs": write_runs_csv(out_dir / "runs.csv", plan, records),
        "summary": write_summary_csv(out_dir / "summary.csv", plan, summaries),
        "paired": write_paired_csv(out_dir / "paired.csv", plan, diffs),
        "markdown": write_summary_md(out_dir / "summary.md", plan, summaries, records, diffs),
    }
    curves = [
        {"config": r.config_index, "run": r.run_index, "seed": r.seed, "curves": r.curves}
        for r in records
        if r.ok and r.curves
    ]
    path = out_dir / "curves.json"
    path.write_text(json.dumps(curves, allow_nan=False), encoding="utf-8")
    files["curves"] = path
    if plots:
        from gcs.experiments.plots import write_comparison_plot, write_curve_plots

        labels = [c.label for c in plan.configurations]
        band = write_curve_plots(out_dir / "curves.png", curves, labels, plan.spec.name)
        if band is not None:
            files["curves_plot"] = band

        ok_rows = [
            [r.metrics for r in records if r.ok and r.config_index == c.index]
            for c in plan.configurations
        ]
        fig = write_comparison_plot(out_dir / "comparison.png", plan, summaries, ok_rows)
        if fig is not None:
            files["plot"] = fig
    return files


def _write_manifest(
    path: Path, plan: SweepPlan, records: Sequence[RunRecord], info: ClusterInfo, wall_s: float
) -> Path:
    """experiment.json: the plan as run, provenance, the cluster, and per-run timing (not in
    runs.csv, which holds only what the seed determines plus the planners' compute-time keys)."""
    spec = plan.spec
    out_dir = path.parent
    tasks = {(t.config_index, t.run_index): t for t in plan.tasks}
    doc: dict[str, Any] = {
        "experiment": spec.model_dump(),
        "scenario_path": str(plan.scenario_path),
        "mission": plan.mission,
        "engine": spec.engine,
        "flight": spec.flight,
        "split": plan.split,
        "base_seed": plan.base_seed,
        "seeds": plan.seeds,
        "configurations": [
            {
                "index": c.index,
                "label": c.label,
                "levels": dict(c.levels),
                "values": {k: format_value(v) for k, v in c.values},
                "duration_s": h,
            }
            for c, h in zip(plan.configurations, horizons(plan), strict=True)
        ],
        "baseline_pairs": baseline_pairs(spec, plan.configurations),
        "metrics": plan.metrics,
        "provenance": provenance(),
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
                "results": _relative(r.results, out_dir),
                "overrides": list(tasks[(r.config_index, r.run_index)].overrides),
            }
            for r in records
        ],
    }
    path.write_text(json.dumps(doc, indent=1), encoding="utf-8")
    return path


def _relative(path: str, base: Path) -> str:
    if not path:
        return ""
    try:
        return str(Path(path).resolve().relative_to(base.resolve()))
    except ValueError:
        return path

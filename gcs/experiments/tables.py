"""A sweep's CSV tables: runs.csv (one row per run), summary.csv (per configuration and
metric) and paired.csv (differences against the baseline configuration); summary.md is
gcs.experiments.markdown.

Rows are sorted (configuration, then run index), floats are written with repr (shortest exact
round trip), nulls as empty cells, so the same sweep writes the same runs.csv byte for byte
apart from the compute-time columns (`*_ms_median`), which measure the machine.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gcs.experiments.plan import SweepPlan
from gcs.experiments.spec import format_value
from gcs.experiments.stats import EventSummary, MetricSummary, PairedDifference, column_order
from gcs.experiments.worker import RunRecord


def cell(value: Any) -> str:
    """One CSV cell."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return format_value(value) if isinstance(value, bool) else str(value)


def sorted_records(records: Sequence[RunRecord]) -> list[RunRecord]:
    """Configuration-major, then run index: independent of completion order."""
    return sorted(records, key=lambda r: (r.config_index, r.run_index))


def write_runs_csv(path: Path, plan: SweepPlan, records: Sequence[RunRecord]) -> Path:
    """runs.csv: config, the varied keys, run, seed, status, every metric, error."""
    recs = sorted_records(records)
    axes = plan.spec.axes()
    metric_keys = column_order(r.metrics for r in recs)
    header = ["config", *axes, "run", "seed", "split", "status", *metric_keys, "error"]
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for r in recs:
            config = plan.configurations[r.config_index]
            w.writerow(
                [
                    config.label,
                    *(config.level(a) for a in axes),
                    r.run_index,
                    r.seed,
                    plan.split,
                    "ok" if r.ok else "error",
                    *(cell(r.metrics.get(k)) for k in metric_keys),
                    r.error,
                ]
            )
    return path


SUMMARY_COLUMNS = (
    "metric",
    "n_runs",
    "n_failed",
    "n",
    "reached",
    "mean",
    "std",
    "ci_low",
    "ci_high",
    "ci_half_width",
    "min",
    "max",
    "reached_k",
    "reached_of",
    "reached_ci_low",
    "reached_ci_high",
    "km_median",
    "km_median_ci_low",
    "km_median_ci_high",
    "horizon_s",
)


def _event_cells(ev: EventSummary | None) -> list[str]:
    if ev is None:
        return [""] * 8
    return [
        str(ev.reached.k),
        str(ev.reached.n),
        cell(ev.reached.ci_low),
        cell(ev.reached.ci_high),
        _censored(ev.median, ev.horizon_s),
        _censored(ev.median_ci_low, ev.horizon_s),
        _censored(ev.median_ci_high, ev.horizon_s),
        cell(ev.horizon_s),
    ]


def _censored(x: float | None, horizon_s: float) -> str:
    """A Kaplan-Meier quantity: "> T" where the estimate never reached it."""
    if x is None:
        return ""
    return f">{horizon_s:g}" if math.isinf(x) else repr(float(x))


def write_summary_csv(path: Path, plan: SweepPlan, summaries: Sequence[MetricSummary]) -> Path:
    """summary.csv: one row per (configuration, metric): n, fraction reached, mean, 95% CI."""
    axes = plan.spec.axes()
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", *axes, *SUMMARY_COLUMNS])
        for s in summaries:
            config = plan.configurations[s.config_index]
            st = s.stats
            w.writerow(
                [
                    config.label,
                    *(config.level(a) for a in axes),
                    s.metric,
                    s.n_runs,
                    s.n_runs - s.n_ok,
                    st.n,
                    cell(s.reached),
                    cell(st.mean),
                    cell(st.std),
                    cell(st.ci_low),
                    cell(st.ci_high),
                    cell(st.half_width),
                    cell(st.lo),
                    cell(st.hi),
                    *_event_cells(s.event),
                ]
            )
    return path


PAIRED_COLUMNS = ("metric", "n_pairs", "n_censored", "mean_diff", "std", "ci_low", "ci_high")


def write_paired_csv(path: Path, plan: SweepPlan, diffs: Sequence[PairedDifference]) -> Path:
    """paired.csv: configuration minus its baseline on the same seeds, per metric."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", "baseline", *PAIRED_COLUMNS])
        for d in diffs:
            st = d.stats
            w.writerow(
                [
                    plan.configurations[d.config_index].label,
                    plan.configurations[d.baseline_index].label,
                    d.metric,
                    st.n,
                    d.n_censored,
                    cell(st.mean),
                    cell(st.std),
                    cell(st.ci_low),
                    cell(st.ci_high),
                ]
            )
    return path

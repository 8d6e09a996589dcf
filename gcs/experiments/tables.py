"""A sweep's tables: runs.csv (one row per run), summary.csv (per configuration and metric) and
summary.md (the headline metrics as a Markdown table for the README, then every metric).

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

from gcs.experiments.metrics import matches
from gcs.experiments.plan import SweepPlan
from gcs.experiments.spec import format_value
from gcs.experiments.stats import MetricSummary, column_order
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
    vary_keys = list(plan.spec.vary)
    metric_keys = column_order(r.metrics for r in recs)
    header = ["config", *vary_keys, "run", "seed", "status", *metric_keys, "error"]
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for r in recs:
            config = plan.configurations[r.config_index]
            values = config.as_dict()
            w.writerow(
                [
                    config.label,
                    *(cell(values[k]) for k in vary_keys),
                    r.run_index,
                    r.seed,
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
)


def write_summary_csv(path: Path, plan: SweepPlan, summaries: Sequence[MetricSummary]) -> Path:
    """summary.csv: one row per (configuration, metric): n, fraction reached, mean, 95% CI."""
    vary_keys = list(plan.spec.vary)
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", *vary_keys, *SUMMARY_COLUMNS])
        for s in summaries:
            config = plan.configurations[s.config_index]
            values = config.as_dict()
            st = s.stats
            w.writerow(
                [
                    config.label,
                    *(cell(values[k]) for k in vary_keys),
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
                ]
            )
    return path


def _decimals(x: float) -> int | None:
    """Decimals that give ~3 significant digits; None = use %.3g (tiny or huge values)."""
    a = abs(x)
    if a >= 1e6 or 0 < a < 1e-3:
        return None
    if a >= 100:
        return 0
    if a >= 10:
        return 1
    if a >= 1:
        return 2
    return 3


def fmt(x: float | None, decimals: int | None = -1) -> str:
    """A number for humans: ~3 significant digits, no exponent below 1e6 (or `decimals`)."""
    if x is None or not math.isfinite(x):
        return "-"
    if decimals == -1 and float(x).is_integer() and abs(x) < 1e6:
        return f"{x:.0f}"  # counts (targets found, violations) read as counts
    d = _decimals(x) if decimals == -1 else decimals
    return f"{x:.3g}" if d is None else f"{x:.{d}f}"


def describe(s: MetricSummary) -> str:
    """`mean ± half` (t interval, both to the mean's precision), `(k/n reached)` for event
    keys, `-` without data."""
    st = s.stats
    if st.mean is None:
        text = "not reached" if s.reached is not None else "-"
        return f"{text} (0/{s.n_ok})" if s.reached is not None else text
    if st.half_width is None or (st.half_width == 0.0 and float(st.mean).is_integer()):
        text = fmt(st.mean) if st.half_width is None else f"{fmt(st.mean)} ± 0"
    else:
        d = _decimals(st.mean)
        text = f"{fmt(st.mean, d)} ± {fmt(st.half_width, d)}"
    if s.reached is not None:
        text += f" ({st.n}/{s.n_ok} reached)"
    return text


def headline_keys(metrics: Sequence[str], summaries: Sequence[MetricSummary]) -> list[str]:
    """The flat keys the requested metrics stand for, in request order."""
    keys: list[str] = []
    available = list(dict.fromkeys(s.metric for s in summaries))
    for m in metrics:
        keys.extend(k for k in available if matches(m, k) and k not in keys)
    return keys


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


def markdown_summary(
    plan: SweepPlan, summaries: Sequence[MetricSummary], records: Sequence[RunRecord]
) -> str:
    """The Markdown report: headline table, every metric, failed runs."""
    spec = plan.spec
    by = {(s.config_index, s.metric): s for s in summaries}
    keys = headline_keys(plan.metrics, summaries)
    n_runs = {c.index: 0 for c in plan.configurations}
    n_ok = dict(n_runs)
    for r in records:
        n_runs[r.config_index] += 1
        n_ok[r.config_index] += int(r.ok)
    fixed = ", ".join(f"`{o}`" for o in spec.override_strings()) or "none"
    lines = [
        f"# Experiment `{spec.name}`",
        "",
        *([spec.description, ""] if spec.description else []),
        f"Scenario `{plan.scenario_path.stem}` ({plan.mission}), direct engine, "
        f"{spec.runs} seed(s) per configuration derived from base seed {plan.base_seed}; "
        f"fixed overrides: {fixed}.",
        "Cells: mean ± 95% confidence half-width (Student t) over the successful runs; "
        "for times to an event, over the runs that reached it, with the count reached.",
        "",
    ]
    if keys:
        lines.append(_row(["configuration", "runs ok", *keys]))
        lines.append(_row(["---"] * (len(keys) + 2)))
        for c in plan.configurations:
            cells = [describe(by[(c.index, k)]) if (c.index, k) in by else "-" for k in keys]
            lines.append(_row([c.label, f"{n_ok[c.index]}/{n_runs[c.index]}", *cells]))
        lines.append("")
    lines += ["## Every metric", ""]
    lines.append(_row(["configuration", "metric", "n", "mean", "95% CI", "reached"]))
    lines.append(_row(["---"] * 6))
    for s in summaries:
        st = s.stats
        ci = "-" if st.ci_low is None else f"[{fmt(st.ci_low)}, {fmt(st.ci_high)}]"
        reached = "" if s.reached is None else f"{st.n}/{s.n_ok}"
        label = plan.configurations[s.config_index].label
        lines.append(_row([label, s.metric, str(st.n), fmt(st.mean), ci, reached]))
    failed = [r for r in sorted_records(records) if not r.ok]
    if failed:
        lines += ["", f"## Failed runs ({len(failed)})", ""]
        lines.append(_row(["configuration", "run", "seed", "error"]))
        lines.append(_row(["---"] * 4))
        for r in failed:
            label = plan.configurations[r.config_index].label
            lines.append(_row([label, str(r.run_index), str(r.seed), r.error]))
    return "\n".join(lines) + "\n"


def write_summary_md(
    path: Path, plan: SweepPlan, summaries: Sequence[MetricSummary], records: Sequence[RunRecord]
) -> Path:
    """summary.md."""
    path.write_text(markdown_summary(plan, summaries, records), encoding="utf-8")
    return path

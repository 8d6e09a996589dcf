"""summary.md: the headline metrics as a Markdown table for the README (intervals and how
they were computed named under it), the paired differences, every metric, the failed runs;
and the number formatting every table and the report share."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from gcs.experiments.metrics import matches
from gcs.experiments.plan import SweepPlan
from gcs.experiments.stats import EventSummary, MetricSummary, PairedDifference
from gcs.experiments.tables import sorted_records
from gcs.experiments.worker import RunRecord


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


def _interval(lo: float | None, hi: float | None, decimals: int | None = -1) -> str:
    if lo is None or hi is None:
        return ""
    return f"[{fmt(lo, decimals)}, {fmt(hi, decimals)}]"


def _km(x: float | None, horizon_s: float, decimals: int | None) -> str:
    if x is None:
        return "-"
    return f"> {horizon_s:g}" if math.isinf(x) else fmt(x, decimals)


def describe_event(ev: EventSummary) -> str:
    """`k/N reached [Wilson], median m [bootstrap]` with the median over every run (runs
    that never reached the event censored at the horizon, Kaplan-Meier)."""
    p = ev.reached
    text = f"{p.k}/{p.n}"
    if p.ci_low is not None and p.ci_high is not None:
        text += f" [{p.ci_low:.2f}, {p.ci_high:.2f}]"
    if ev.median is None:
        return text + ", no successful run"
    d = _decimals(ev.median) if math.isfinite(ev.median) else 0
    text += f", median {_km(ev.median, ev.horizon_s, d)}"
    if ev.median_ci_low is not None and ev.median_ci_high is not None:
        lo = _km(ev.median_ci_low, ev.horizon_s, d)
        hi = _km(ev.median_ci_high, ev.horizon_s, d)
        text += f" [{lo}, {hi}]"
    return text


def describe(s: MetricSummary) -> str:
    """A table cell: `mean ± half` (t interval, both to the mean's precision) for ordinary
    keys; the censored description for times to an event; `-` without data."""
    if s.event is not None:
        return describe_event(s.event)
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


def describe_difference(d: PairedDifference) -> str:
    """`+mean [lo, hi]` of a paired difference (n pairs; censored pairs noted)."""
    st = d.stats
    if st.mean is None:
        return "-"
    scale = max(abs(st.mean), st.half_width or 0.0)
    dec = _decimals(scale) if scale else 2
    text = f"{st.mean:+.3g}" if dec is None else f"{st.mean:+.{dec}f}"
    if st.ci_low is not None:
        text += f" {_interval(st.ci_low, st.ci_high, dec)}"
    if d.n_censored:
        text += f" ({d.n_censored} censored)"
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


INTERVALS_NOTE = (
    "Cells: mean ± 95% half-width (Student t) over the successful runs; times to an event: "
    "runs that reached it of ALL runs (failed ones count as not reached) with a 95% Wilson "
    "interval, and the Kaplan-Meier median over the successful runs with the ones that never "
    'reached it censored at the horizon ("> T": the estimate never fell to one half), 95% '
    "percentile-bootstrap interval. Differences: configuration minus baseline run by run on "
    "the same seeds, mean and 95% t-interval of the differences."
)


def seeds_text(plan: SweepPlan) -> str:
    """Which seeds ran, and from which split."""
    seeds = plan.seeds
    if plan.split == "base":
        return f"{len(seeds)} seed(s) derived from base seed {plan.base_seed} (split: base)"
    span = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"
    return f"{len(seeds)} {plan.split} seed(s) {span}"


def markdown_summary(
    plan: SweepPlan,
    summaries: Sequence[MetricSummary],
    records: Sequence[RunRecord],
    diffs: Sequence[PairedDifference] = (),
) -> str:
    """The Markdown report: headline table, paired differences, every metric, failed runs."""
    spec = plan.spec
    by = {(s.config_index, s.metric): s for s in summaries}
    keys = headline_keys(plan.metrics, summaries)
    n_runs = {c.index: 0 for c in plan.configurations}
    n_ok = dict(n_runs)
    for r in records:
        n_runs[r.config_index] += 1
        n_ok[r.config_index] += int(r.ok)
    fixed = ", ".join(f"`{o}`" for o in spec.override_strings()) or "none"
    engine = spec.engine + (f" ({spec.flight} flight)" if plan.mission == "search" else "")
    lines = [
        f"# Experiment `{spec.name}`",
        "",
        *([spec.description, ""] if spec.description else []),
        f"Scenario `{plan.scenario_path.stem}` ({plan.mission}), {engine} engine, "
        f"{seeds_text(plan)} per configuration; fixed overrides: {fixed}.",
        *(
            ["", "**Not evaluation seeds: numbers from this sweep are not for the README.**"]
            if plan.split != "evaluation"
            else []
        ),
        "",
        INTERVALS_NOTE,
        "",
    ]
    if keys:
        lines.append(_row(["configuration", "runs ok", *keys]))
        lines.append(_row(["---"] * (len(keys) + 2)))
        for c in plan.configurations:
            cells = [describe(by[(c.index, k)]) if (c.index, k) in by else "-" for k in keys]
            lines.append(_row([c.label, f"{n_ok[c.index]}/{n_runs[c.index]}", *cells]))
        lines.append("")
    head = [d for d in diffs if d.metric in keys]
    if head:
        lines += ["## Paired differences against the baseline", ""]
        lines.append(_row(["configuration", "baseline", "pairs", *keys]))
        lines.append(_row(["---"] * (len(keys) + 3)))
        pairs = list(dict.fromkeys((d.config_index, d.baseline_index) for d in head))
        dby = {(d.config_index, d.metric): d for d in head}
        confs = plan.configurations
        for ci, bi in pairs:
            cells = [describe_difference(dby[(ci, k)]) if (ci, k) in dby else "-" for k in keys]
            n = max(dby[(ci, k)].stats.n for k in keys if (ci, k) in dby)
            lines.append(_row([confs[ci].label, confs[bi].label, str(n), *cells]))
        lines.append("")
    lines += ["## Every metric", ""]
    lines.append(_row(["configuration", "metric", "n", "mean", "95% CI (t)", "min", "max"]))
    lines.append(_row(["---"] * 7))
    for s in summaries:
        st = s.stats
        # a time to an event: no t-interval of the runs that reached it (it would hide the rest)
        interval = "-" if s.event is not None else _interval(st.ci_low, st.ci_high) or "-"
        label = plan.configurations[s.config_index].label
        mean = describe(s) if s.event is not None else fmt(st.mean)
        row = [label, s.metric, str(st.n), mean, interval, fmt(st.lo), fmt(st.hi)]
        lines.append(_row(row))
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
    path: Path,
    plan: SweepPlan,
    summaries: Sequence[MetricSummary],
    records: Sequence[RunRecord],
    diffs: Sequence[PairedDifference] = (),
) -> Path:
    """summary.md."""
    path.write_text(markdown_summary(plan, summaries, records, diffs), encoding="utf-8")
    return path

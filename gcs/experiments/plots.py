"""Figures of a sweep: a comparison (one panel per headline metric, configurations side by
side) and curves over time with 95 % bands across runs (one line per configuration).

Bars are means with 95% t-interval error bars, except times to an event: the Kaplan-Meier
median over every run (runs that never reached it censored at the horizon; hatched when the
median is "> T") with its bootstrap interval; the individual runs are drawn as dots over them
(a sweep of 5-20 seeds is small enough that the reader should see the spread, not only a bar).
With exactly two varied keys the bars are grouped by the first key and coloured by the second
(e.g. delay on the axis, compensation on/off as colours). Time-to-event panels note how many runs
reached the event above each bar.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gcs.experiments.markdown import headline_keys
from gcs.experiments.plan import SweepPlan
from gcs.experiments.stats import MetricSummary

MAX_COLS = 3


def _layout(plan: SweepPlan) -> tuple[list[float], list[str], list[int], list[str], float]:
    """x position per configuration, tick positions/labels, colour index per configuration,
    legend labels, bar width."""
    configs = plan.configurations
    keys = plan.spec.axes()
    if len(keys) == 2:
        first = list(dict.fromkeys(c.levels[0][1] for c in configs))
        second = list(dict.fromkeys(c.levels[1][1] for c in configs))
        width = 0.8 / len(second)
        xs, colours = [], []
        for c in configs:
            g = first.index(c.levels[0][1])
            h = second.index(c.levels[1][1])
            xs.append(g - 0.4 + width * (h + 0.5))
            colours.append(h)
        leaf0 = keys[0].rsplit(".", 1)[-1]
        leaf1 = keys[1].rsplit(".", 1)[-1]
        ticks = [f"{leaf0}={v}" for v in first]
        return xs, ticks, colours, [f"{leaf1}={v}" for v in second], width
    xs = [float(c.index) for c in configs]
    return xs, [c.label for c in configs], [c.index for c in configs], [], 0.7


def write_comparison_plot(
    path: Path,
    plan: SweepPlan,
    summaries: Sequence[MetricSummary],
    ok_rows_by_config: Sequence[Sequence[Mapping[str, Any]]],
) -> Path | None:
    """comparison.png; None when there is nothing numeric to plot (e.g. every run failed)."""
    keys = headline_keys(plan.metrics, summaries)
    if not keys:
        return None
    by = {(s.config_index, s.metric): s for s in summaries}
    xs, tick_labels, colour_idx, legend, width = _layout(plan)
    grouped = bool(legend)
    ncols = min(MAX_COLS, len(keys))
    nrows = math.ceil(len(keys) / ncols)
    many = len(tick_labels) > 4 or max(len(t) for t in tick_labels) > 14
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(4.6 * ncols, (3.6 if many else 3.1) * nrows), squeeze=False
    )
    cmap = plt.get_cmap("tab10")
    for ax, key in zip(axes.flat, keys, strict=False):
        for c, x, ci in zip(plan.configurations, xs, colour_idx, strict=True):
            s = by.get((c.index, key))
            if s is None:
                continue
            st = s.stats
            colour = cmap(ci % 10)
            ev = s.event
            if ev is not None and ev.median is not None:
                # times to an event: the Kaplan-Meier median over every run, censored runs at
                # the horizon (hatched bar = "> T"), bootstrap interval
                h = ev.horizon_s
                med = min(ev.median, h)
                lo = min(ev.median_ci_low if ev.median_ci_low is not None else med, h)
                hi = min(ev.median_ci_high if ev.median_ci_high is not None else med, h)
                hatch = "//" if math.isinf(ev.median) else None
                ax.bar(x, med, width * 0.9, color=colour, alpha=0.55, edgecolor=colour, hatch=hatch)
                ax.errorbar(
                    x, med, yerr=[[med - lo], [hi - med]], fmt="none", ecolor="black", capsize=4
                )
            elif st.mean is not None:
                yerr = None if st.half_width is None else [[st.half_width], [st.half_width]]
                ax.bar(x, st.mean, width * 0.9, color=colour, alpha=0.55, edgecolor=colour)
                if yerr is not None:
                    ax.errorbar(x, st.mean, yerr=yerr, fmt="none", ecolor="black", capsize=4)
            vals = [float(r[key]) for r in ok_rows_by_config[c.index] if r.get(key) is not None]
            if vals:
                jitter = np.linspace(-0.25, 0.25, len(vals)) * width if len(vals) > 1 else [0.0]
                ax.plot(
                    x + np.asarray(jitter),
                    vals,
                    "o",
                    ms=3,
                    color="black",
                    alpha=0.5,
                    zorder=3,
                )
            if s.reached is not None:
                ax.annotate(
                    f"{ev.reached.k}/{ev.reached.n}" if ev is not None else f"{st.n}/{s.n_ok}",
                    (x, 1.0),
                    xycoords=("data", "axes fraction"),
                    ha="center",
                    va="bottom",
                    fontsize=7,
                )
        if not any(by[(c.index, key)].stats.n for c in plan.configurations if (c.index, key) in by):
            ax.text(0.5, 0.5, "no values", transform=ax.transAxes, ha="center", color="grey")
        ax.set_xlim(min(xs) - 0.6, max(xs) + 0.6)
        event = any(s.reached is not None for s in summaries if s.metric == key)
        ax.set_title(key, fontsize=9, pad=12 if event else 6)
        ticks = list(range(len(tick_labels))) if grouped else xs
        ax.set_xticks(ticks)
        ax.set_xticklabels(
            tick_labels, rotation=30 if many else 0, ha="right" if many else "center", fontsize=7
        )
        ax.grid(axis="y", alpha=0.3)
        ax.tick_params(axis="y", labelsize=7)
    for ax in list(axes.flat)[len(keys) :]:
        ax.axis("off")
    if grouped:
        handles = [
            plt.Rectangle((0, 0), 1, 1, color=cmap(i % 10), alpha=0.55) for i in range(len(legend))
        ]
        fig.legend(
            handles,
            legend,
            loc="upper center",
            bbox_to_anchor=(0.5, 1.0 - 0.3 / fig.get_figheight()),
            ncol=len(legend),
            fontsize=8,
            frameon=False,
        )
    fig.suptitle(
        f"{plan.spec.name}: mean ± 95% t-interval over {plan.spec.runs} {plan.split} seed(s), "
        "dots = runs; times to an event: Kaplan-Meier median over every run, bootstrap "
        "interval, hatched = not reached by half (> T)",
        fontsize=10,
    )
    header_in = 0.45 if legend else 0.3  # suptitle, then the legend in one row
    top = 1.0 - header_in / fig.get_figheight()
    fig.tight_layout(rect=(0.0, 0.0, 1.0, top))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


CURVE_LABELS = {
    "coverage_fraction": "coverage fraction",
    "targets_found": "targets found",
    "false_detections": "false detections",
    "entropy_bits": "map entropy (bits)",
    "leader_following_error_m": "centroid-leader error (m)",
    "neighbor_error_mean_m": "neighbour distance error (m)",
    "velocity_mismatch_m_s": "velocity mismatch (m/s)",
    "min_ugv_pair_distance_m": "closest UGV pair (m)",
    "uav_center_distance_m": "UAV-centre distance (m)",
}
GRID_POINTS = 200


def hold_on_grid(
    t_s: Sequence[float], values: Sequence[float | None], grid: np.ndarray
) -> np.ndarray:
    """A run's samples read on a common time grid, each grid time taking the newest sample at or
    before it (NaN before the first sample or where the sample is null)."""
    t = np.asarray(t_s, dtype=float)
    v = np.array([np.nan if x is None else float(x) for x in values])
    k = np.searchsorted(t, grid + 1e-9, side="right") - 1
    out = np.where(k >= 0, v[np.clip(k, 0, len(v) - 1)], np.nan)
    return np.where(grid <= t[-1] + 1e-9, out, np.nan)


def band(
    samples: np.ndarray, confidence: float = 0.95
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, low, high) across runs (rows) at every time (columns): Student-t interval of the
    mean where at least two runs have a value, the mean alone where one has."""
    from scipy import stats as sstats

    n = np.sum(np.isfinite(samples), axis=0)
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)  # columns with < 2 values: no band
        mean = np.nanmean(np.where(n > 0, samples, 0.0), axis=0) if samples.size else samples
        mean = np.where(n > 0, mean, np.nan)
        sd = np.nanstd(samples, axis=0, ddof=1) if samples.shape[0] > 1 else np.zeros_like(mean)
        tq = sstats.t.ppf(0.5 + 0.5 * confidence, np.maximum(n - 1, 1))
        half = np.where(n > 1, tq * sd / np.sqrt(np.maximum(n, 1)), 0.0)
    return mean, mean - half, mean + half


def write_curve_plots(
    path: Path,
    curves: Sequence[Mapping[str, Any]],
    labels: Sequence[str],
    title: str,
) -> Path | None:
    """One panel per curve key: each configuration's mean over its runs with the 95 % t band.

    curves: curves.json entries ({"config", "run", "curves": {"t_s": [...], key: [...]}}).
    """
    by_config: dict[int, list[Mapping[str, Any]]] = {}
    for entry in curves:
        if entry.get("curves", {}).get("t_s"):
            by_config.setdefault(int(entry["config"]), []).append(entry["curves"])
    if not by_config:
        return None
    keys = list(
        dict.fromkeys(k for runs in by_config.values() for c in runs for k in c if k != "t_s")
    )
    t_end = max(c["t_s"][-1] for runs in by_config.values() for c in runs)
    grid = np.linspace(0.0, float(t_end), GRID_POINTS)
    minutes = t_end > 1200
    x = grid / 60.0 if minutes else grid
    ncols = min(2, len(keys))
    nrows = math.ceil(len(keys) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.5 * ncols, 3.4 * nrows), squeeze=False)
    cmap = plt.get_cmap("tab10")
    for ax, key in zip(axes.flat, keys, strict=False):
        for ci, runs in sorted(by_config.items()):
            rows = [hold_on_grid(c["t_s"], c[key], grid) for c in runs if key in c]
            if not rows:
                continue
            mean, lo, hi = band(np.vstack(rows))
            colour = cmap(ci % 10)
            ax.plot(x, mean, color=colour, lw=1.3, label=f"{labels[ci]} (n={len(rows)})")
            ax.fill_between(x, lo, hi, color=colour, alpha=0.2, lw=0)
        ax.set_title(CURVE_LABELS.get(key, key), fontsize=9)
        ax.set_xlabel("time (min)" if minutes else "time (s)", fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(keys) :]:
        ax.axis("off")
    handles, names = axes.flat[0].get_legend_handles_labels()
    fig.legend(
        handles, names, loc="lower center", ncol=min(4, len(names)), fontsize=7, frameon=False
    )
    fig.suptitle(f"{title}: mean over runs, 95 % t band", fontsize=10)
    legend_rows = math.ceil(len(names) / 4)
    fig.tight_layout(rect=(0.0, 0.05 + 0.03 * legend_rows, 1.0, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

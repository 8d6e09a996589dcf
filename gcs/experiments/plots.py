"""Comparison figure of a sweep: one panel per headline metric, configurations side by side.

Bars are means with 95% t-interval error bars; the individual runs are drawn as dots over them
(a sweep of 5-20 seeds is small enough that the reader should see the spread, not only a bar).
With exactly two varied keys the bars are grouped by the first key and coloured by the second
(e.g. delay on the axis, compensation on/off as colours). Time-to-event panels note how many runs
reached the event above each bar.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gcs.experiments.plan import SweepPlan
from gcs.experiments.spec import format_value
from gcs.experiments.stats import MetricSummary
from gcs.experiments.tables import headline_keys

MAX_COLS = 3


def _layout(plan: SweepPlan) -> tuple[list[float], list[str], list[int], list[str], float]:
    """x position per configuration, tick positions/labels, colour index per configuration,
    legend labels, bar width."""
    configs = plan.configurations
    keys = list(plan.spec.vary)
    if len(keys) == 2:
        first = list(dict.fromkeys(format_value(c.values[0][1]) for c in configs))
        second = list(dict.fromkeys(format_value(c.values[1][1]) for c in configs))
        width = 0.8 / len(second)
        xs, colours = [], []
        for c in configs:
            g = first.index(format_value(c.values[0][1]))
            h = second.index(format_value(c.values[1][1]))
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
            if st.mean is not None:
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
                    f"{st.n}/{s.n_ok}",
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
        f"{plan.spec.name}: mean ± 95% CI over {plan.spec.runs} seed(s), dots = runs", fontsize=10
    )
    header_in = 0.45 if legend else 0.3  # suptitle, then the legend in one row
    top = 1.0 - header_in / fig.get_figheight()
    fig.tight_layout(rect=(0.0, 0.0, 1.0, top))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

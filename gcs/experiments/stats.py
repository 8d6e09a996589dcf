"""Per-configuration statistics of a sweep: mean and 95% t-interval, fraction reached.

Runs within a configuration differ only by seed, so each metric's values are treated as an
i.i.d. sample: the interval is mean +- t_{(1+c)/2, n-1} s / sqrt(n) with s the sample standard
deviation (ddof = 1). With one value there is no interval (None), with none no mean either.
For time-to-event keys (convergence_time_s, ...), null means "not reached": `reached` is the
fraction of successful runs with a value, and the statistics describe those runs only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from gcs.experiments.metrics import is_event_key, is_timing_key


@dataclass(frozen=True)
class MeanCI:
    """Mean, sample standard deviation and two-sided confidence interval of n values."""

    n: int
    mean: float | None
    std: float | None
    ci_low: float | None
    ci_high: float | None

    @property
    def half_width(self) -> float | None:
        """Half the interval's width (the "+-" of a table)."""
        if self.ci_low is None or self.ci_high is None:
            return None
        return 0.5 * (self.ci_high - self.ci_low)


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> MeanCI:
    """Student-t interval for the mean (the runs are few: 5-20, so not the normal 1.96)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    x = np.asarray([float(v) for v in values], dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("mean_ci: values must be finite (nulls are filtered by the caller)")
    n = int(x.size)
    if n == 0:
        return MeanCI(0, None, None, None, None)
    mean = float(x.mean())
    if n == 1:
        return MeanCI(1, mean, None, None, None)
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + 0.5 * confidence, n - 1)) * std / math.sqrt(n)
    return MeanCI(n, mean, std, mean - half, mean + half)


@dataclass(frozen=True)
class MetricSummary:
    """One metric of one configuration."""

    config_index: int
    metric: str
    n_runs: int
    n_ok: int
    stats: MeanCI
    reached: float | None


def numeric_keys(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """Columns holding numbers (or nulls) in every row that has them, in first-seen order."""
    order: dict[str, bool] = {}
    for row in rows:
        for k, v in row.items():
            ok = v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
            order[k] = order.get(k, True) and ok
    return [k for k, numeric in order.items() if numeric]


def summarize_config(
    config_index: int,
    ok_rows: Sequence[Mapping[str, Any]],
    n_runs: int,
    keys: Sequence[str],
    confidence: float = 0.95,
) -> list[MetricSummary]:
    """Statistics of each key over one configuration's successful runs."""
    out: list[MetricSummary] = []
    for key in keys:
        values = [float(r[key]) for r in ok_rows if r.get(key) is not None]
        reached = None
        if is_event_key(key) and ok_rows:
            reached = len(values) / len(ok_rows)
        out.append(
            MetricSummary(
                config_index, key, n_runs, len(ok_rows), mean_ci(values, confidence), reached
            )
        )
    return out


def column_order(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """Every key in first-seen order, compute-time keys last (they are the only columns that
    differ between two runs of the same sweep)."""
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            seen.setdefault(k, None)
    keys = list(seen)
    return [k for k in keys if not is_timing_key(k)] + [k for k in keys if is_timing_key(k)]


def summarize_sweep(
    ok_rows_by_config: Sequence[Sequence[Mapping[str, Any]]],
    n_runs_by_config: Sequence[int],
    confidence: float = 0.95,
) -> list[MetricSummary]:
    """Statistics of every numeric key for every configuration (configuration-major); keys are
    the same for all configurations so the table is rectangular."""
    all_rows = [r for rows in ok_rows_by_config for r in rows]
    keys = [k for k in column_order(all_rows) if k in set(numeric_keys(all_rows))]
    out: list[MetricSummary] = []
    for i, (rows, n_runs) in enumerate(zip(ok_rows_by_config, n_runs_by_config, strict=True)):
        out.extend(summarize_config(i, rows, n_runs, keys, confidence))
    return out

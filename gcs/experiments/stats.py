"""Per-configuration statistics of a sweep, every interval at 95 % unless asked otherwise.

- Means: Student-t interval, mean +- t_{(1+c)/2, n-1} s / sqrt(n) (ddof = 1), over the
  successful runs that have the value (runs differ only by seed: an i.i.d. sample).
- Fractions (a time-to-event key reached, e.g. converged): Wilson score interval over EVERY
  run of the configuration, failed runs counted as not reached.
- Times to an event: Kaplan-Meier over every successful run, a run that never reached the
  event censored at the mission horizon; the median is the first time the estimate drops to
  0.5 or below, "> T" when it never does; its interval is a percentile bootstrap over runs.
- Comparisons: paired differences run by run on the same seeds (config minus its baseline),
  mean and t-interval of the differences; a time to an event enters censored at the horizon
  (so a difference involving a censored run is a bound: counted in n_censored).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from gcs.experiments.metrics import is_event_key, is_timing_key

Row = Mapping[str, object]
BOOTSTRAP_SAMPLES = 2000
BOOTSTRAP_SEED = 20240601  # fixed: the same sweep gives the same intervals


@dataclass(frozen=True)
class MeanCI:
    """Mean, sample standard deviation and two-sided t-interval of n values (and their range)."""

    n: int
    mean: float | None
    std: float | None
    ci_low: float | None
    ci_high: float | None
    lo: float | None = None
    hi: float | None = None

    @property
    def half_width(self) -> float | None:
        """Half the interval's width (the "+-" of a table)."""
        if self.ci_low is None or self.ci_high is None:
            return None
        return 0.5 * (self.ci_high - self.ci_low)


def _check_confidence(confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")


def mean_ci(values: Iterable[float], confidence: float = 0.95) -> MeanCI:
    """Student-t interval for the mean (the runs are few: 5-20, so not the normal 1.96)."""
    _check_confidence(confidence)
    x = np.asarray([float(v) for v in values], dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("mean_ci: values must be finite (nulls are filtered by the caller)")
    n = int(x.size)
    if n == 0:
        return MeanCI(0, None, None, None, None)
    mean, lo, hi = float(x.mean()), float(x.min()), float(x.max())
    if n == 1:
        return MeanCI(1, mean, None, None, None, lo, hi)
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + 0.5 * confidence, n - 1)) * std / math.sqrt(n)
    return MeanCI(n, mean, std, mean - half, mean + half, lo, hi)


@dataclass(frozen=True)
class Proportion:
    """k of n with its Wilson score interval."""

    k: int
    n: int
    ci_low: float | None
    ci_high: float | None

    @property
    def fraction(self) -> float | None:
        """k / n (None for n = 0)."""
        return self.k / self.n if self.n else None


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> Proportion:
    """Wilson score interval (good at k = 0 or k = n, where the Wald interval collapses)."""
    _check_confidence(confidence)
    if not 0 <= k <= n:
        raise ValueError(f"wilson_interval: need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return Proportion(0, 0, None, None)
    z = float(stats.norm.ppf(0.5 + 0.5 * confidence))
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return Proportion(k, n, max(0.0, centre - half), min(1.0, centre + half))


def kaplan_meier(
    times: Sequence[float] | np.ndarray, events: Sequence[bool] | np.ndarray
) -> tuple[list[float], list[float]]:
    """Product-limit estimate: (event times, survival just after each). At a tie an event
    comes before a censoring (the usual convention)."""
    t = np.asarray(times, dtype=float)
    e = np.asarray(events, dtype=bool)
    if t.shape != e.shape:
        raise ValueError("kaplan_meier: times and events differ in length")
    out_t: list[float] = []
    out_s: list[float] = []
    s = 1.0
    for u in np.unique(t[e]):
        at_risk = int(np.count_nonzero(t >= u))
        d = int(np.count_nonzero((t == u) & e))
        s *= 1.0 - d / at_risk
        out_t.append(float(u))
        out_s.append(s)
    return out_t, out_s


def km_median(times: Sequence[float] | np.ndarray, events: Sequence[bool] | np.ndarray) -> float:
    """Smallest time with survival <= 0.5; inf when the estimate never gets there."""
    for u, s in zip(*kaplan_meier(times, events), strict=True):
        if s <= 0.5 + 1e-12:
            return u
    return math.inf


@dataclass(frozen=True)
class EventSummary:
    """A time-to-event key over every run: reached fraction and the censored median."""

    reached: Proportion  # over every run, failed ones as not reached
    median: float | None  # inf = "> horizon"; None = no successful run
    median_ci_low: float | None
    median_ci_high: float | None  # inf = unbounded above within the horizon
    horizon_s: float


def event_summary(
    values: Sequence[float | None],
    n_failed: int,
    horizon_s: float,
    confidence: float = 0.95,
    n_boot: int = BOOTSTRAP_SAMPLES,
) -> EventSummary:
    """values: the successful runs' times (None = not reached, censored at the horizon)."""
    reached = sum(v is not None for v in values)
    prop = wilson_interval(reached, len(values) + n_failed, confidence)
    if not values:
        return EventSummary(prop, None, None, None, horizon_s)
    t = np.array([horizon_s if v is None else float(v) for v in values])
    e = np.array([v is not None for v in values])
    med = km_median(t, e)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, len(t), size=(n_boot, len(t)))
    boots = np.array([km_median(t[i], e[i]) for i in idx])
    a = 0.5 * (1.0 - confidence)
    lo, hi = (float(np.quantile(boots, q, method="inverted_cdf")) for q in (a, 1 - a))
    return EventSummary(prop, med, lo, hi, horizon_s)


@dataclass(frozen=True)
class MetricSummary:
    """One metric of one configuration."""

    config_index: int
    metric: str
    n_runs: int
    n_ok: int
    stats: MeanCI
    reached: float | None  # fraction of successful runs with a value (time-to-event keys)
    event: EventSummary | None = None


def numeric_keys(rows: Iterable[Row]) -> list[str]:
    """Columns holding numbers (or nulls) in every row that has them, in first-seen order."""
    order: dict[str, bool] = {}
    for row in rows:
        for k, v in row.items():
            ok = v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
            order[k] = order.get(k, True) and ok
    return [k for k, numeric in order.items() if numeric]


def summarize_config(
    config_index: int,
    ok_rows: Sequence[Row],
    n_runs: int,
    keys: Sequence[str],
    confidence: float = 0.95,
    horizon_s: float | None = None,
) -> list[MetricSummary]:
    """Statistics of each key over one configuration's runs (n_runs counts failed ones)."""
    out: list[MetricSummary] = []
    n_failed = n_runs - len(ok_rows)
    for key in keys:
        raw = [r.get(key) for r in ok_rows]
        values = [float(v) for v in raw if v is not None]  # type: ignore[arg-type]
        reached = event = None
        if is_event_key(key):
            reached = len(values) / len(ok_rows) if ok_rows else None
            if horizon_s is not None:
                times = [None if v is None else float(v) for v in raw]  # type: ignore[arg-type]
                event = event_summary(times, n_failed, horizon_s, confidence)
        out.append(
            MetricSummary(
                config_index,
                key,
                n_runs,
                len(ok_rows),
                mean_ci(values, confidence),
                reached,
                event,
            )
        )
    return out


def column_order(rows: Iterable[Row]) -> list[str]:
    """Every key in first-seen order, compute-time keys last (they are the only columns that
    differ between two runs of the same sweep)."""
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            seen.setdefault(k, None)
    keys = list(seen)
    return [k for k in keys if not is_timing_key(k)] + [k for k in keys if is_timing_key(k)]


def sweep_keys(rows: Iterable[Row]) -> list[str]:
    """The numeric columns of a sweep, in table order."""
    rows = list(rows)
    numeric = set(numeric_keys(rows))
    return [k for k in column_order(rows) if k in numeric]


def summarize_sweep(
    ok_rows_by_config: Sequence[Sequence[Row]],
    n_runs_by_config: Sequence[int],
    confidence: float = 0.95,
    horizons_s: Sequence[float] | None = None,
) -> list[MetricSummary]:
    """Statistics of every numeric key for every configuration (configuration-major); keys are
    the same for all configurations so the table is rectangular. With horizons (each
    configuration's mission duration) time-to-event keys get the censored statistics."""
    keys = sweep_keys(r for rows in ok_rows_by_config for r in rows)
    out: list[MetricSummary] = []
    for i, (rows, n_runs) in enumerate(zip(ok_rows_by_config, n_runs_by_config, strict=True)):
        horizon = None if horizons_s is None else horizons_s[i]
        out.extend(summarize_config(i, rows, n_runs, keys, confidence, horizon))
    return out


@dataclass(frozen=True)
class PairedDifference:
    """config minus baseline, run by run on the same seeds, for one metric."""

    config_index: int
    baseline_index: int
    metric: str
    stats: MeanCI
    n_censored: int = 0  # pairs where a time to an event was censored at the horizon


def paired_difference(
    a: Sequence[float | None],
    b: Sequence[float | None],
    confidence: float = 0.95,
    censor_at_s: float | None = None,
) -> tuple[MeanCI, int]:
    """Mean and t-interval of a_i - b_i over the pairs where both exist. With censor_at_s, a
    None is a time censored there (the pair counts, and is counted in the second result)."""
    if len(a) != len(b):
        raise ValueError(f"paired_difference: {len(a)} vs {len(b)} runs")
    diffs: list[float] = []
    censored = 0
    for x, y in zip(a, b, strict=True):
        if censor_at_s is not None:
            censored += int(x is None or y is None)
            x = censor_at_s if x is None else x
            y = censor_at_s if y is None else y
        if x is None or y is None:
            continue
        diffs.append(float(x) - float(y))
    return mean_ci(diffs, confidence), censored


def paired_differences(
    rows_by_config: Sequence[Sequence[Row | None]],
    pairs: Sequence[tuple[int, int]],
    keys: Sequence[str],
    horizons_s: Sequence[float],
    confidence: float = 0.95,
) -> list[PairedDifference]:
    """rows_by_config[c][i]: run i of configuration c (None = failed: the pair is dropped and
    the failure is in the configuration's own counts); pairs: (config, baseline)."""
    out: list[PairedDifference] = []
    for c, b in pairs:
        both = [
            (x, y)
            for x, y in zip(rows_by_config[c], rows_by_config[b], strict=True)
            if x is not None and y is not None
        ]
        for key in keys:
            a_vals = [_number(x.get(key)) for x, _ in both]
            b_vals = [_number(y.get(key)) for _, y in both]
            censor = max(horizons_s[c], horizons_s[b]) if is_event_key(key) else None
            st, n_cens = paired_difference(a_vals, b_vals, confidence, censor)
            out.append(PairedDifference(c, b, key, st, n_cens))
    return out


def _number(v: object) -> float | None:
    return None if v is None else float(v)  # type: ignore[arg-type]

"""Known answers for the sweep statistics: Wilson, Kaplan-Meier, the censored median and its
bootstrap, paired differences, and the across-run bands of the curve figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.experiments.plots import band, hold_on_grid
from gcs.experiments.stats import (
    event_summary,
    kaplan_meier,
    km_median,
    mean_ci,
    paired_difference,
    paired_differences,
    summarize_config,
    wilson_interval,
)

Z_975 = 1.959963984540054
T_975_DF3 = 3.182446305284263


def test_wilson_zero_and_all_have_closed_forms() -> None:
    # k = 0: [0, z^2 / (n + z^2)]; k = n: [n / (n + z^2), 1]
    lo0 = wilson_interval(0, 10)
    assert lo0.ci_low == pytest.approx(0.0, abs=1e-12)
    assert lo0.ci_high == pytest.approx(Z_975**2 / (10 + Z_975**2), rel=1e-9)
    hi = wilson_interval(10, 10)
    assert hi.ci_low == pytest.approx(10 / (10 + Z_975**2), rel=1e-9)
    assert hi.ci_high == pytest.approx(1.0)
    assert hi.fraction == 1.0 and wilson_interval(0, 0).fraction is None


@pytest.mark.parametrize(("k", "n"), [(1, 10), (8, 10), (17, 20), (3, 7)])
def test_wilson_bounds_solve_the_score_equation(k: int, n: int) -> None:
    # the Wilson bounds are the p with |k/n - p| = z sqrt(p (1 - p) / n)
    r = wilson_interval(k, n)
    for p in (r.ci_low, r.ci_high):
        assert p is not None
        assert (k / n - p) ** 2 == pytest.approx(Z_975**2 * p * (1 - p) / n, rel=1e-9)
    assert r.ci_low is not None and r.ci_high is not None
    assert r.ci_low < k / n < r.ci_high


def test_wilson_eight_of_ten_by_hand() -> None:
    # centre (0.8 + z^2/20) / (1 + z^2/10), half z sqrt(0.016 + z^2/400) / (1 + z^2/10)
    r = wilson_interval(8, 10)
    assert (r.ci_low, r.ci_high) == pytest.approx((0.4901625, 0.9433178), abs=1e-6)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        wilson_interval(11, 10)


def test_kaplan_meier_hand_example() -> None:
    # t: 1 2 2+ 3 4+ ; at 1: 5 at risk, S = 4/5; at 2: 4 at risk (the censoring at 2 is still
    # at risk), S = 0.8 * 3/4 = 0.6; at 3: 2 at risk, S = 0.6 * 1/2 = 0.3
    t, s = kaplan_meier([1, 2, 2, 3, 4], [True, True, False, True, False])
    assert t == [1.0, 2.0, 3.0]
    assert s == pytest.approx([0.8, 0.6, 0.3])
    assert km_median([1, 2, 2, 3, 4], [True, True, False, True, False]) == 3.0
    assert km_median([5, 6], [False, False]) == math.inf


def test_censored_median_is_not_the_median_of_converged_runs() -> None:
    # 3 of 5 converged (10, 12, 14 s), 2 never did in 200 s: S drops 0.8, 0.6, 0.4 -> median 14
    # (the converged-only median would say 12 and hide the two failures)
    ev = event_summary([10.0, None, 12.0, None, 14.0], n_failed=0, horizon_s=200.0)
    assert ev.median == 14.0
    assert (ev.reached.k, ev.reached.n) == (3, 5)
    # fewer than half converged: the median is "> horizon" (inf)
    ev2 = event_summary([10.0, None, None], n_failed=0, horizon_s=200.0)
    assert ev2.median == math.inf and ev2.median_ci_high == math.inf


def test_failed_runs_count_as_not_reached_and_bootstrap_is_reproducible() -> None:
    ev = event_summary([10.0, 11.0], n_failed=1, horizon_s=50.0)
    assert (ev.reached.k, ev.reached.n) == (2, 3)
    times = [9.0, 10.0, 11.0, 12.0, None, 13.0, 8.0]
    a = event_summary(times, 0, 60.0)
    b = event_summary(times, 0, 60.0)
    assert (a.median_ci_low, a.median_ci_high) == (b.median_ci_low, b.median_ci_high)
    assert a.median is not None and a.median_ci_low is not None and a.median_ci_high is not None
    assert a.median_ci_low <= a.median <= a.median_ci_high
    rows = [{"convergence_time_s": v} for v in times]
    (s,) = summarize_config(0, rows, 8, ["convergence_time_s"], horizon_s=60.0)
    assert s.event is not None and (s.event.reached.k, s.event.reached.n) == (6, 8)


def test_paired_difference_by_hand() -> None:
    # d = (1, 2, 2, 3): mean 2, s = sqrt(2/3), half = t_{0.975,3} s / 2
    st, cens = paired_difference([1, 2, 3, 4, None], [0, 0, 1, 1, 7])
    assert cens == 0 and st.n == 4 and st.mean == pytest.approx(2.0)
    assert st.half_width == pytest.approx(T_975_DF3 * math.sqrt(2 / 3) / 2, rel=1e-9)
    # a time never reached enters at the horizon, and is counted
    st2, cens2 = paired_difference([None, 5.0], [10.0, 3.0], censor_at_s=20.0)
    assert cens2 == 1 and st2.mean == pytest.approx(6.0)
    with pytest.raises(ValueError, match="runs"):
        paired_difference([1.0], [1.0, 2.0])


def test_paired_differences_pair_runs_by_index_and_drop_failed_pairs() -> None:
    a = [{"x": 1.0}, None, {"x": 3.0}]
    b = [{"x": 0.5}, {"x": 9.0}, {"x": 1.0}]
    (d,) = paired_differences([b, a], [(1, 0)], ["x"], [100.0, 100.0])
    assert (d.config_index, d.baseline_index, d.stats.n) == (1, 0, 2)
    assert d.stats.mean == pytest.approx(mean_ci([0.5, 2.0]).mean)


def test_hold_on_grid_and_band() -> None:
    grid = np.array([0.0, 0.5, 1.0, 2.5, 4.0])
    held = hold_on_grid([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, None, 3.0], grid)
    assert held[:3].tolist() == [0.0, 0.0, 1.0]
    assert math.isnan(held[3]) and math.isnan(held[4])  # a null sample, then past the end
    m, lo, hi = band(np.array([[1.0, 2.0], [3.0, np.nan]]))
    assert m.tolist() == [2.0, 2.0] and lo[1] == hi[1] == 2.0  # one run: the value alone
    expect = mean_ci([1.0, 3.0])
    assert (lo[0], hi[0]) == pytest.approx((expect.ci_low, expect.ci_high))

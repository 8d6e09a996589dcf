"""Sweep statistics: Student-t intervals against hand-computed values, event keys, flattening."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.experiments.metrics import (
    check_metrics,
    flatten,
    is_event_key,
    is_timing_key,
    run_metrics,
    targets_found_at,
)
from gcs.experiments.stats import (
    column_order,
    mean_ci,
    numeric_keys,
    summarize_config,
    summarize_sweep,
)

# Student t quantiles from a printed table (two-sided 95% / 90%).
T_975_DF1 = 12.706205
T_975_DF4 = 2.776445
T_95_DF4 = 2.131847


def test_mean_ci_five_values_by_hand() -> None:
    # x = 1..5: mean 3, s^2 = (4+1+0+1+4)/4 = 2.5, half = t * sqrt(2.5) / sqrt(5) = t / sqrt(2)
    r = mean_ci([1, 2, 3, 4, 5])
    assert r.n == 5
    assert r.mean == pytest.approx(3.0)
    assert r.std == pytest.approx(math.sqrt(2.5))
    assert r.half_width == pytest.approx(T_975_DF4 / math.sqrt(2.0), rel=1e-6)
    assert r.ci_low == pytest.approx(3.0 - T_975_DF4 / math.sqrt(2.0), rel=1e-6)
    assert r.ci_high == pytest.approx(3.0 + T_975_DF4 / math.sqrt(2.0), rel=1e-6)


def test_mean_ci_two_values_and_other_confidence() -> None:
    # x = (2, 4): s = sqrt(2), s / sqrt(2) = 1, so the half-width is the t quantile itself.
    r = mean_ci([2.0, 4.0])
    assert r.mean == pytest.approx(3.0)
    assert r.half_width == pytest.approx(T_975_DF1, rel=1e-6)
    r90 = mean_ci([1, 2, 3, 4, 5], confidence=0.90)
    assert r90.half_width == pytest.approx(T_95_DF4 / math.sqrt(2.0), rel=1e-6)


def test_mean_ci_degenerate_samples() -> None:
    assert mean_ci([]).mean is None and mean_ci([]).n == 0
    one = mean_ci([7.5])
    assert (one.n, one.mean, one.std, one.half_width) == (1, 7.5, None, None)
    same = mean_ci([4.0, 4.0, 4.0])
    assert same.half_width == pytest.approx(0.0) and same.ci_low == pytest.approx(4.0)
    with pytest.raises(ValueError, match="finite"):
        mean_ci([1.0, math.nan])
    with pytest.raises(ValueError, match="confidence"):
        mean_ci([1.0, 2.0], confidence=1.0)


def test_event_key_fraction_reached_and_conditional_mean() -> None:
    rows = [
        {"convergence_time_s": 10.0, "velocity_mismatch_m_s": 1.0},
        {"convergence_time_s": None, "velocity_mismatch_m_s": 3.0},
        {"convergence_time_s": 14.0, "velocity_mismatch_m_s": 2.0},
        {"convergence_time_s": None, "velocity_mismatch_m_s": 2.0},
    ]
    conv, vel = summarize_config(0, rows, 5, ["convergence_time_s", "velocity_mismatch_m_s"])
    assert conv.reached == pytest.approx(0.5)
    assert conv.stats.n == 2 and conv.stats.mean == pytest.approx(12.0)
    assert (conv.n_runs, conv.n_ok) == (5, 4)
    assert vel.reached is None
    assert vel.stats.n == 4 and vel.stats.mean == pytest.approx(2.0)


def test_summarize_sweep_is_rectangular_and_numeric_only() -> None:
    a = [{"x": 1.0, "name": "a", "step_ms_median": 3.0}, {"x": 3.0, "name": "b"}]
    b = [{"x": 10.0, "y": 5}]
    out = summarize_sweep([a, b], [2, 1])
    metrics = [(s.config_index, s.metric) for s in out]
    assert metrics == [
        (0, "x"),
        (0, "y"),
        (0, "step_ms_median"),
        (1, "x"),
        (1, "y"),
        (1, "step_ms_median"),
    ]
    assert out[0].stats.mean == pytest.approx(2.0)
    assert out[1].stats.n == 0  # config 0 never reported y
    assert numeric_keys(a + b) == ["x", "step_ms_median", "y"]


def test_flatten_nested_summary() -> None:
    summary = {
        "coverage_fraction": {"1800": 0.25, "3600": np.float64(0.5)},
        "target_first_detection_s": {"T1": 120.0, "T2": None},
        "targets_found": np.int64(1),
        "converged": True,
        "bad": float("nan"),
        "pair": [1.0, 2.0],
        "label": "de",
    }
    flat = flatten(summary)
    assert flat == {
        "coverage_fraction.1800": 0.25,
        "coverage_fraction.3600": 0.5,
        "target_first_detection_s.T1": 120.0,
        "target_first_detection_s.T2": None,
        "targets_found": 1,
        "converged": 1,
        "bad": None,
        "pair.0": 1.0,
        "pair.1": 2.0,
        "label": "de",
    }
    assert type(flat["coverage_fraction.3600"]) is float
    assert type(flat["targets_found"]) is int
    with pytest.raises(ValueError):
        flatten(3.0)


def test_targets_found_at_checkpoints() -> None:
    first = {"T1": 100.0, "T2": 1800.0, "T3": 2500.0, "T4": None}
    assert targets_found_at(first, [600, 1800, 3600]) == {"600": 1, "1800": 2, "3600": 3}
    # past the end of a shortened mission the count is unknown, like coverage_fraction
    assert targets_found_at(first, [1800, 3600], duration_s=2000.0) == {"1800": 2, "3600": None}


def test_run_metrics_adds_derived_keys() -> None:
    summary = {
        "coverage_fraction": {"1800": 0.3, "3600": 0.6},
        "target_first_detection_s": {"T1": 50.0, "T2": 2000.0},
        "targets_found": 2,
    }
    row = run_metrics(summary, {"t_95_coverage_s": None, "planner": "de", "wall_s": 3.0})
    assert row["targets_found_at.1800"] == 1 and row["targets_found_at.3600"] == 2
    assert "t_95_coverage_s" in row and row["t_95_coverage_s"] is None
    assert "wall_s" not in row and "planner" not in row
    flocking = run_metrics({"convergence_time_s": 9.0}, {})
    assert flocking == {"convergence_time_s": 9.0}


def test_key_kinds() -> None:
    assert is_event_key("convergence_time_s")
    assert is_event_key("target_first_detection_s.T3")
    assert not is_event_key("velocity_mismatch_m_s")
    assert is_timing_key("control_step_ms_median") and is_timing_key("decision_ms_median")
    assert not is_timing_key("min_ugv_pair_distance_m")
    rows = [{"control_step_ms_median": 1.0, "a": 1}, {"b": 2}]
    assert column_order(rows) == ["a", "b", "control_step_ms_median"]


def test_check_metrics_refuses_typos() -> None:
    check_metrics(["coverage_fraction.1800", "targets_found_at.3600", "targets_found"], "search")
    check_metrics(["convergence_time_s"], "flocking")
    with pytest.raises(ValueError, match="convergence_tme_s"):
        check_metrics(["convergence_tme_s"], "flocking")
    with pytest.raises(ValueError, match="not a search summary key"):
        check_metrics(["convergence_time_s"], "search")


def test_mavlink_runs_count_lost_vehicles() -> None:
    extra = {"mavlink": {"events": [{"kind": "lost"}, {"kind": "found"}, {"kind": "lost"}]}}
    assert run_metrics({"targets_found": 3}, extra)["link_lost_events"] == 2
    assert "link_lost_events" not in run_metrics({"targets_found": 3}, {})

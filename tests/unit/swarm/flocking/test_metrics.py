"""Flocking metrics on configurations whose answers are known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.engines.results import FLOCKING_SUMMARY_KEYS
from gcs.swarm.flocking.metrics import (
    FlockingRecorder,
    convergence_time,
    is_converged,
    min_pair_distance,
    uav_metrics,
    ugv_metrics,
)

D, R = 15.0, 18.0


def _hexagon(d: float) -> np.ndarray:
    ang = np.radians(np.arange(6) * 60.0)
    return np.vstack([[0.0, 0.0], d * np.column_stack([np.cos(ang), np.sin(ang)])])


def test_perfect_lattice_following_the_leader() -> None:
    pos = _hexagon(D) + np.array([100.0, 50.0])
    vel = np.tile([3.0, 4.0], (7, 1))
    m = ugv_metrics(pos, vel, np.array([100.0, 50.0]), np.array([3.0, 4.0]), D, R)
    assert m["neighbor_error_mean_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["neighbor_error_max_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["velocity_mismatch_m_s"] == 0.0
    assert m["leader_following_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["min_ugv_pair_distance_m"] == pytest.approx(D)
    assert m["ugv_components"] == 1
    assert is_converged(m, D)


def test_errors_components_and_spacing() -> None:
    pos = np.array([[0.0, 0.0], [12.0, 0.0], [500.0, 0.0], [516.0, 0.0]])
    vel = np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
    m = ugv_metrics(pos, vel, np.array([257.0, 0.0]), np.zeros(2), D, R)
    assert m["neighbor_error_mean_m"] == pytest.approx(2.0)  # |12-15| and |16-15|
    assert m["neighbor_error_max_m"] == pytest.approx(3.0)
    assert m["velocity_mismatch_m_s"] == pytest.approx(0.5)
    assert m["ugv_components"] == 2
    assert m["min_ugv_pair_distance_m"] == pytest.approx(12.0)
    assert m["leader_following_error_m"] == pytest.approx(0.0)
    assert not is_converged(m, D)


def test_min_pair_distance_dense_and_kdtree_paths_agree() -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(0.0, 1000.0, (600, 3))
    i, j = np.triu_indices(600, k=1)
    brute = np.min(np.linalg.norm(pts[i] - pts[j], axis=-1))
    assert min_pair_distance(pts) == pytest.approx(brute)
    assert min_pair_distance(pts[:1]) == float("inf")


def test_convergence_needs_ten_seconds_held() -> None:
    t = np.arange(0.0, 30.0, 0.5)
    ok = (t >= 5.0) & ~((t > 9.0) & (t < 10.0))  # a dip at 9.5 s restarts the clock
    assert convergence_time(t, ok) == pytest.approx(10.0)
    assert convergence_time(t, t >= 25.0) is None  # only 4.5 s left in the run


def test_uav_metrics() -> None:
    uav = np.array([[382.0, 0.0, -1000.0], [0.0, -382.0, -1150.0]])
    m = uav_metrics(uav, np.zeros(2))
    np.testing.assert_allclose(m["uav_center_distance_each_m"], [382.0, 382.0])
    assert m["min_uav_pair_distance_m"] == pytest.approx(np.sqrt(2 * 382.0**2 + 150.0**2))


def test_recorder_summary_has_the_design_keys_and_uses_the_last_30_s() -> None:
    rec = FlockingRecorder(D, R)
    pos = _hexagon(D)
    for k in range(101):
        t = k * 1.0
        shift = 0.0 if t >= 40.0 else 30.0  # off the leader for the first 40 s
        rec.record(
            t,
            pos + shift,
            np.zeros((7, 2)),
            np.zeros(2),
            np.zeros(2),
            np.array([[382.0, 0.0, -1000.0], [-382.0, 0.0, -1150.0]]),
            np.array([110, 120]),
        )
        rec.record_control_step(t, 0.004)
    s = rec.summary()
    assert set(s) == set(FLOCKING_SUMMARY_KEYS)
    assert s["convergence_time_s"] == pytest.approx(40.0)
    assert s["leader_following_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert s["ugv_components"] == 1
    assert s["uav_center_distance_m"] == pytest.approx(382.0)
    assert s["min_ugv_pair_distance_all_m"] == pytest.approx(s["min_ugv_pair_distance_m"])
    assert s["control_step_ms_median"] == pytest.approx(4.0)
    series = rec.series()
    assert len(series["t_s"]) == 101 and series["uav_speed_min_m_s"][0] == 110


def test_whole_run_min_pair_sees_the_transient_the_steady_window_does_not() -> None:
    rec = FlockingRecorder(D, R)
    lattice = _hexagon(D)
    for k in range(61):
        pos = lattice.copy()
        if k == 2:  # a close pass early in the run
            pos[1] = pos[0] + np.array([3.0, 0.0])
        rec.record(float(k), pos, np.zeros((7, 2)), np.zeros(2), np.zeros(2), None, None)
    s = rec.summary()
    assert s["min_ugv_pair_distance_m"] == pytest.approx(D)
    assert s["min_ugv_pair_distance_all_m"] == pytest.approx(3.0)

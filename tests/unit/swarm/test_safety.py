"""The separation monitor on hand-made trajectories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gcs.swarm.safety as safety
from gcs.config.safety import SafetyConfig
from gcs.swarm.safety import SAFETY_SUMMARY_KEYS, SeparationMonitor


def _monitor() -> SeparationMonitor:
    return SeparationMonitor(7.5, 1.0, 150.0, 100.0)


def _pass(miss_m: float, v_rel: float, rate_hz: float, span_s: float = 4.0):
    """Two UGVs on parallel lines miss_m apart, closing at v_rel, closest at t = span / 2."""
    t = np.arange(0.0, span_s + 1e-9, 1.0 / rate_hz)
    x = v_rel * (t - span_s / 2.0)
    return t, [np.array([[0.0, 0.0], [xk, miss_m]]) for xk in x]


@pytest.mark.parametrize("rate_hz", [50.0, 4.0])
def test_two_ugvs_passing_at_a_known_distance(rate_hz: float) -> None:
    mon = _monitor()
    for tk, pos in zip(*_pass(3.0, 10.0, rate_hz), strict=True):
        mon.update(tk, pos, ugv_ids=np.array([101, 102]))
    s = mon.summary()
    assert set(s) == set(SAFETY_SUMMARY_KEYS)
    assert s["safety_ugv_min_distance_m"] == pytest.approx(3.0)
    assert s["safety_ugv_min_t_s"] == pytest.approx(2.0)
    assert s["safety_ugv_min_ids"] == [101, 102]
    assert s["safety_ugv_violations"] == 1
    # inside 7.5 m while |x| < sqrt(7.5^2 - 3^2): exact whatever the rate (straight lines)
    assert s["safety_ugv_violation_s"] == pytest.approx(2 * math.sqrt(7.5**2 - 9.0) / 10.0)
    assert s["safety_ugv_contacts"] == 0 and s["safety_ugv_contact_s"] == 0.0
    assert mon.alerts() == []


def test_a_contact_of_known_duration_and_the_live_alerts() -> None:
    mon = _monitor()
    t = np.arange(0.0, 10.0 + 1e-9, 0.1)
    gap = np.interp(t, [0.0, 2.0, 5.0, 7.0, 10.0], [20.0, 0.5, 0.5, 20.0, 20.0])
    alerts_at_3s = None
    for tk, g in zip(t, gap, strict=True):
        mon.update(tk, np.array([[0.0, 0.0], [g, 0.0], [100.0, 0.0]]))
        if abs(tk - 3.0) < 1e-9:
            alerts_at_3s = mon.alerts()
    s = mon.summary()
    # the gap is linear between samples: 1 m at t = 19 / 9.75 closing, 5 + 0.5 / 9.75 opening
    assert s["safety_ugv_contacts"] == 1
    assert s["safety_ugv_contact_s"] == pytest.approx(5.0 + 0.5 / 9.75 - 19.0 / 9.75)
    assert s["safety_ugv_violation_s"] == pytest.approx(5.0 + 7.0 / 9.75 - 12.5 / 9.75)
    assert s["safety_ugv_min_distance_m"] == pytest.approx(0.5)
    assert {a.kind for a in alerts_at_3s} == {"ugv_radius", "ugv_contact"}
    assert all(a.ids == (0, 1) and a.distance_m == pytest.approx(0.5) for a in alerts_at_3s)


def test_uav_loss_of_known_duration_counted_as_aviation_does() -> None:
    mon = _monitor()
    # same altitude band (80 m apart), 100 m horizontal miss, closing at 200 m/s, sampled 1 Hz
    for tk in np.arange(0.0, 20.0 + 1e-9, 1.0):
        x = 200.0 * (tk - 10.0)
        mon.update(tk, uav_pos_ned_m=np.array([[0.0, 0.0, -1000.0], [x, 100.0, -1080.0]]))
    s = mon.summary()
    assert s["safety_uav_losses"] == 1
    assert s["safety_uav_loss_s"] == pytest.approx(2 * math.sqrt(150.0**2 - 100.0**2) / 200.0)
    assert s["safety_uav_min_horizontal_m"] == pytest.approx(100.0)
    assert s["safety_uav_min_vertical_m"] == pytest.approx(80.0)
    assert s["safety_uav_min_distance_m"] == pytest.approx(math.hypot(100.0, 80.0))


def test_uavs_vertically_apart_over_each_other_are_not_a_loss() -> None:
    mon = _monitor()
    for tk in np.arange(0.0, 10.0, 0.5):
        a = 400.0 * np.array([math.cos(0.26 * tk), math.sin(0.26 * tk)])
        mon.update(
            tk, uav_pos_ned_m=np.array([[*a, -1000.0], [*a, -1150.0], [*(a + 5.0), -1300.0]])
        )
    s = mon.summary()
    assert s["safety_uav_losses"] == 0 and s["safety_uav_loss_s"] == 0.0
    assert s["safety_uav_min_horizontal_m"] is None  # no pair was ever vertically close
    assert s["safety_uav_min_vertical_m"] == pytest.approx(150.0)


def test_an_episode_ends_when_a_vehicle_leaves_the_fleet() -> None:
    mon = _monitor()
    mon.update(0.0, np.array([[0.0, 0.0], [3.0, 0.0]]), ugv_ids=np.array([7, 9]))
    mon.update(1.0, np.array([[0.0, 0.0], [3.0, 0.0]]), ugv_ids=np.array([7, 9]))
    mon.update(2.0, np.array([[0.0, 0.0]]), ugv_ids=np.array([7]))
    s = mon.summary()
    assert s["safety_ugv_violations"] == 1
    assert s["safety_ugv_violation_s"] == pytest.approx(1.0)  # last seen together at 1 s


def test_kdtree_path_equals_dense_path(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(3)
    pos = rng.uniform(0.0, 200.0, (300, 2))
    vel = rng.normal(0.0, 3.0, (300, 2))
    runs = []
    for dense_max in (10_000, 16):
        monkeypatch.setattr(safety, "DENSE_MAX", dense_max)
        mon = _monitor()
        for k in range(30):
            mon.update(0.2 * k, pos + vel * 0.2 * k)
        runs.append(mon.summary())
    ids = [r.pop("safety_ugv_min_ids") for r in runs]
    assert ids[0] == ids[1]
    assert runs[0] == pytest.approx(runs[1])
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    assert runs[0]["safety_ugv_min_distance_m"] <= d.min() + 1e-12


def test_config_thresholds_and_bad_input() -> None:
    mon = SeparationMonitor.from_config(SafetyConfig(), d_m=15.0)
    assert mon.ugv_radius_m == pytest.approx(7.5)
    assert SeparationMonitor.from_config(SafetyConfig(ugv_radius_m=5.0), 15.0).ugv_radius_m == 5.0
    with pytest.raises(ValueError, match="ugv_contact_m"):
        SeparationMonitor(1.0, 2.0, 150.0, 100.0)
    with pytest.raises(ValueError, match="ids"):
        mon.update(0.0, np.zeros((3, 2)), ugv_ids=np.array([1, 2]))
    mon.update(1.0, np.zeros((1, 2)))
    with pytest.raises(ValueError, match="before"):
        mon.update(0.5, np.zeros((1, 2)))
    empty = _monitor().summary()
    assert empty["safety_ugv_min_distance_m"] is None and empty["safety_samples"] == 0

"""The UAVs' Smith predictor: known answers for the autopilot model, command timing, latency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.flocking import FlockingConfig
from gcs.config.vehicles import UavAirframe, UavFleetConfig, UgvFleetConfig
from gcs.swarm.flocking.controller import FlockingController, UavStates
from gcs.swarm.flocking.delay_buffers import UgvCentre
from gcs.swarm.flocking.uav_prediction import (
    CommandHistory,
    LatencyEstimator,
    UavModel,
    predict_states,
)

AIRFRAME = UavAirframe(v_min_m_s=40.0, v_max_m_s=80.0, turn_radius_min_m=200.0)
MODEL = UavModel.from_airframe(AIRFRAME)


def _state(v: float = 50.0, chi: float = 0.3) -> np.ndarray:
    return np.array([[v, 0.0, chi, 100.0, -50.0, -1000.0]])


def _no_commands() -> tuple[np.ndarray, np.ndarray]:
    return np.full((1, 4), np.inf), np.zeros((1, 4, 3))


def test_no_elapsed_time_returns_the_state() -> None:
    x = _state()
    t, c = _no_commands()
    out = predict_states(x, np.array([5.0]), np.array([5.0]), t, c, np.zeros(1), MODEL)
    assert np.array_equal(out, x)
    out = predict_states(x, np.array([5.0]), np.array([4.0]), t, c, np.zeros(1), MODEL)
    assert np.array_equal(out, x)


def test_holding_course_is_straight_line_extrapolation() -> None:
    x = _state(50.0, 0.3)
    t, c = _no_commands()
    out = predict_states(x, np.array([0.0]), np.array([3.7]), t, c, np.zeros(1), MODEL)
    want = x[0, 3:5] + 50.0 * 3.7 * np.array([math.cos(0.3), math.sin(0.3)])
    assert out[0, 3:5] == pytest.approx(want, abs=1e-9)
    assert out[0, :3] == pytest.approx(x[0, :3])


def test_a_hard_turn_flies_the_minimum_radius_circle() -> None:
    # commanded heading 2 rad to the right: chi_dot saturates at v / R_min (0.25 rad/s < pi/9)
    x = _state(50.0, 0.0)
    t = np.array([[-10.0, np.inf, np.inf, np.inf]])
    c = np.zeros((1, 4, 3))
    c[0, 0] = (50.0, 0.0, 2.0 + 0.0)
    dur = 4.0  # 1 rad of turn: the error stays above the saturation threshold (2 - 1 > 0.25)
    out = predict_states(x, np.array([0.0]), np.array([dur]), t, c, np.zeros(1), MODEL)
    w = 50.0 / 200.0
    assert out[0, 2] == pytest.approx(w * dur, abs=1e-9)
    # right turn from north: centre 200 m east; position on the circle
    centre = x[0, 3:5] + np.array([0.0, 200.0])
    want = centre + 200.0 * np.array([math.sin(w * dur), -math.cos(w * dur)])
    assert out[0, 3:5] == pytest.approx(want, abs=0.05)


def test_a_command_acts_only_after_the_downlink_delay() -> None:
    # sent at t = 1 s, 2 s downlink: straight until 3 s, then first-order toward 0.1 rad
    x = _state(50.0, 0.0)
    t = np.array([[1.0, np.inf, np.inf, np.inf]])
    c = np.zeros((1, 4, 3))
    c[0, 0] = (50.0, 0.0, 0.1)
    down = np.array([2.0])
    at3 = predict_states(x, np.array([0.0]), np.array([3.0]), t, c, down, MODEL)
    assert at3[0, 2] == pytest.approx(0.0) and at3[0, 4] == pytest.approx(-50.0)
    at6 = predict_states(x, np.array([0.0]), np.array([6.0]), t, c, down, MODEL, max_step_s=0.01)
    want = 0.1 * (1.0 - math.exp(-AIRFRAME.omega_chi_1_s * 3.0))
    assert at6[0, 2] == pytest.approx(want, rel=2e-3)


def test_command_history_keeps_the_newest_in_time_order() -> None:
    h = CommandHistory(capacity=3)
    ids = np.array([7, 9])
    for k in range(5):
        h.record(ids, float(k), np.full((2, 3), float(k)))
    t, c = h.arrays(np.array([9, 7, 11]))
    assert t[0].tolist() == [2.0, 3.0, 4.0] and t[1].tolist() == [2.0, 3.0, 4.0]
    assert c[0, :, 0].tolist() == [2.0, 3.0, 4.0]
    assert np.all(np.isinf(t[2]))  # never commanded
    with pytest.raises(ValueError, match="capacity"):
        CommandHistory(0)


def test_latency_is_the_median_age_at_first_sight() -> None:
    est = LatencyEstimator(window=3)
    assert est.estimate(1) == 0.0
    for stamp, seen in ((0.0, 1.0), (0.0, 1.5), (0.2, 1.3), (0.4, 1.5), (0.6, 3.6)):
        est.observe(1, stamp, seen)
    # first sights: 1.0 (0.0), 1.1 (0.2), 1.1 (0.4), 3.0 (0.6); the repeat of 0.0 is ignored
    assert est.estimate(1) == pytest.approx(1.1)


def _controller() -> FlockingController:
    return FlockingController(
        FlockingConfig(), UgvFleetConfig(), UavFleetConfig(airframe=AIRFRAME), seed=0
    )


def test_fresh_stamps_and_no_delay_give_the_same_commands() -> None:
    states = UavStates(
        np.array([1, 2]),
        np.array([[50.0, 0.0, 0.3, 0.0, 0.0, -1000.0], [50.0, 0.0, 2.0, 900.0, 300.0, -1100.0]]),
    )
    centre = UgvCentre(np.array([400.0, 200.0]), np.array([1.0, 0.5]), 9.5)
    plain = _controller().guide_uavs(10.0, states, centre)
    stamped = _controller().guide_uavs(10.0, states, centre, np.full(2, 10.0), np.zeros(2))
    assert stamped.vel_ned_m_s == pytest.approx(plain.vel_ned_m_s)


def test_a_delayed_state_is_guided_from_where_the_uav_will_be() -> None:
    # a 2 s old state, 2 s downlink, the UAV heading straight for the centre: the command is the
    # one for the state 4 s further along (4 s x 50 m/s closer), not for the stale one
    x = np.array([[50.0, 0.0, 0.0, 0.0, 0.0, -1000.0]])
    states = UavStates(np.array([1]), x)
    centre = UgvCentre(np.array([5000.0, 0.0]), np.zeros(2), 10.0)
    ctrl = _controller()
    cmd = ctrl.guide_uavs(10.0, states, centre, np.array([8.0]), np.array([2.0]))
    moved = UavStates(np.array([1]), x + np.array([[0, 0, 0, 200.0, 0, 0]]))
    want = _controller().guide_uavs(12.0, moved, centre)
    assert cmd.vel_ned_m_s == pytest.approx(want.vel_ned_m_s, abs=1e-6)

"""FlockingController: the mission's decisions without I/O (shared by both engines)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.swarm.flocking.controller import FlockingController, UavStates
from gcs.swarm.flocking.delay_buffers import UgvCentre, UgvStatus


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("heterogeneous")


def _status(t: float, n: int = 6, shift: float = 0.0, active=None) -> UgvStatus:
    rng = np.random.default_rng(int(abs(t) * 10) + 1)
    side = 3
    pos = np.array([(1000.0 + 15 * (k % side), 1000.0 + 15 * (k // side)) for k in range(n)])
    pos = pos + rng.normal(0.0, 1.0, pos.shape) + shift
    vel = np.tile([17.0, 17.0], (n, 1)) + rng.normal(0.0, 0.5, pos.shape)
    return UgvStatus(
        np.arange(101, 101 + n),
        pos,
        vel,
        np.full(n, t),
        None if active is None else np.asarray(active),
    )


def test_plan_shape_ids_centre_and_sequence_length(scenario) -> None:
    ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=1)
    st = _status(0.0)
    plan = ctl.plan_ugvs(0.0, st)
    assert plan.plan_id == 1 and plan.t0_s == 0.0 and plan.dt_s == 1.0
    assert plan.acc_ne_m_s2.shape == (6, scenario.flocking.sequence_length, 2)
    assert plan.acc_ne_m_s2.shape[1] <= 8  # one SWARM_ACCEL_SEQUENCE
    np.testing.assert_array_equal(plan.ids, st.ids)
    np.testing.assert_allclose(plan.centre.pos_ne_m, plan.predicted_pos_ne_m.mean(axis=0))
    assert np.all(np.abs(plan.acc_ne_m_s2) <= scenario.ugv.accel_max_m_s2 + 1e-12)
    assert ctl.plan_ugvs(1.0, _status(1.0)).plan_id == 2


def test_deterministic_for_a_seed(scenario) -> None:
    plans = []
    for _ in range(2):
        ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=5)
        plans.append([ctl.plan_ugvs(float(t), _status(float(t))).acc_ne_m_s2 for t in range(3)])
    for a, b in zip(*plans, strict=True):
        np.testing.assert_array_equal(a, b)


def test_stale_reports_are_carried_forward_with_the_plans_sent(scenario) -> None:
    ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=1)
    ctl.plan_ugvs(0.0, _status(0.0))
    old = _status(0.5)
    plan = ctl.plan_ugvs(1.0, old)  # reports stamped 0.5 s, planned at 1.0 s
    # Carried forward by half a period: positions moved by about v * 0.5 s.
    moved = plan.predicted_pos_ne_m - old.pos_ne_m
    np.testing.assert_allclose(moved.mean(axis=0), old.vel_ne_m_s.mean(axis=0) * 0.5, atol=3.0)


def test_measured_delay_sets_the_committed_lead(scenario) -> None:
    ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=1)
    plans = {}
    for t in range(8):
        # Rovers report executing plan (t - 2) at vehicle time t + 0.1: a 2 s downlink delay.
        active = np.full(6, max(t - 2, 0)) if t >= 3 else np.zeros(6, dtype=int)
        plans[t + 1] = ctl.plan_ugvs(float(t), _status(t + 0.1 - 1.0, active=active))
    assert ctl.delay.estimate_s() == pytest.approx(2.1, abs=0.05)
    last = plans[8]
    assert last.lead_steps == 3  # floor(2.1) + 1: arrival strictly inside the committed part
    prev = plans[7]
    # The committed elements are what the rovers execute anyway: the older plans' elements.
    np.testing.assert_allclose(
        last.acc_ne_m_s2[:, : last.lead_steps - 1], prev.acc_ne_m_s2[:, 1 : last.lead_steps]
    )


def test_without_compensation_states_are_used_as_received(scenario) -> None:
    cfg = scenario.flocking.model_copy(update={"delay_compensation": False})
    ctl = FlockingController(cfg, scenario.ugv, scenario.uav, seed=1)
    st = _status(0.3)
    plan = ctl.plan_ugvs(1.0, st)
    np.testing.assert_array_equal(plan.predicted_pos_ne_m, st.pos_ne_m)
    assert plan.lead_steps == 0
    assert plan.acc_ne_m_s2.shape[1] == cfg.horizon_steps


def test_fleet_changes_keep_planning(scenario) -> None:
    ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=1)
    ctl.plan_ugvs(0.0, _status(0.0, n=6))
    ctl.status.forget(106)
    plan = ctl.plan_ugvs(1.0, _status(1.0, n=5))
    assert plan.acc_ne_m_s2.shape[0] == 5


def test_guide_uavs_per_uav_centres_and_holding_course(scenario) -> None:
    ctl = FlockingController(scenario.flocking, scenario.ugv, scenario.uav, seed=1)
    state = np.array(
        [
            [150.0, 0.0, math.radians(30.0), 0.0, 0.0, -1000.0],
            [150.0, 0.0, math.radians(200.0 - 360.0), 5000.0, 5000.0, -1150.0],
        ]
    )
    uavs = UavStates(np.array([1, 2]), state)
    centre = UgvCentre(np.array([3000.0, 3000.0]), np.array([10.0, 10.0]), 0.0)
    cmd = ctl.guide_uavs(1.0, uavs, [centre, None])
    assert math.degrees(cmd.chi_rad[0]) == pytest.approx(45.0, abs=0.5)  # to the centre
    assert math.degrees(cmd.chi_rad[1]) == pytest.approx(-160.0, abs=0.5)  # holds its course
    assert np.all(cmd.speed_m_s >= scenario.uav.airframe.v_min_m_s)
    with pytest.raises(ValueError, match="centres"):
        ctl.guide_uavs(1.0, uavs, [centre])

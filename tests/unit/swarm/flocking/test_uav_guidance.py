"""UAV velocity-vector guidance (6.28, 6.29 fixed, the two cases of 6.2.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.flocking import UavGuidanceConfig
from gcs.config.vehicles import UavAirframe
from gcs.swarm.flocking.uav_guidance import GuidanceParams, guide_uavs, ned_velocity

AF = UavAirframe()
P = GuidanceParams.from_config(UavGuidanceConfig(), AF)
R = AF.v_min_m_s / (math.pi / 12)


def _state(n: float, e: float, alt: float, v: float, chi_deg: float, gamma: float = 0.0):
    return [v, gamma, math.radians(chi_deg), n, e, -alt]


def test_r_circle_is_v_min_over_omega_circle() -> None:
    assert P.r_circle_m == pytest.approx(100.0 / (math.pi / 12))


def test_case_1_heads_for_the_centre_a_little_faster() -> None:
    state = np.array([_state(5000.0, 0.0, 1000.0, 150.0, 90.0)])
    cmd = guide_uavs(state, np.zeros(2), np.zeros(2), P)
    assert cmd.case[0] == 1
    assert math.degrees(cmd.chi_rad[0]) == pytest.approx(180.0)  # due south, to the centre
    assert cmd.speed_m_s[0] == pytest.approx(150.0 + P.goto_speed_increase_m_s)


def test_case_2_on_the_circle_flies_tangent_at_the_circling_airspeed() -> None:
    state = np.array([_state(R, 0.0, 1000.0, 110.0, 90.0)])
    cmd = guide_uavs(state, np.zeros(2), np.zeros(2), P)
    assert cmd.case[0] == 2
    horiz = cmd.vel_ned_m_s[0, :2]
    assert abs(horiz[0]) < 1e-6 * np.linalg.norm(horiz)  # tangent: no radial component
    assert cmd.speed_m_s[0] == pytest.approx(P.circle_speed_m_s)


def test_moving_centre_keeps_airspeed_and_adds_the_centre_velocity() -> None:
    state = np.array([_state(R, 0.0, 1000.0, 110.0, 90.0)])
    vc = np.array([25.0, 0.0])
    cmd = guide_uavs(state, np.zeros(2), vc, P)
    assert cmd.speed_m_s[0] == pytest.approx(P.circle_speed_m_s)
    rel = cmd.vel_ned_m_s[0, :2] - vc
    assert abs(rel[0]) < 1e-6 * np.linalg.norm(rel)  # relative motion still tangent


def test_altitude_layers_by_priority() -> None:
    states = np.array([_state(R, 0.0, 1000.0, 110.0, 90.0), _state(-R, 0.0, 1000.0, 110.0, 270.0)])
    cmd = guide_uavs(states, np.zeros(2), np.zeros(2), P)
    assert cmd.gamma_rad[0] == pytest.approx(0.0, abs=1e-9)  # rank 0 holds the base layer
    assert cmd.gamma_rad[1] > 0.0  # rank 1 climbs to its layer


def test_collision_weight_in_unit_interval_grows_as_closest_approach_shrinks() -> None:
    cfg = UavGuidanceConfig(altitude_layer_m=0.0)
    p = GuidanceParams.from_config(cfg, AF)
    weights = []
    for miss in (400.0, 100.0, 40.0, 0.0):
        # Head-on at the same altitude, offset sideways by `miss` metres.
        states = np.array(
            [_state(0.0, 0.0, 1000.0, 150.0, 0.0), _state(2000.0, miss, 1000.0, 150.0, 180.0)]
        )
        cmd = guide_uavs(states, np.array([50000.0, 0.0]), np.zeros(2), p)
        assert cmd.c_a[0] == 0.0  # highest priority never yields
        assert 0.0 <= cmd.c_a[1] < 1.0
        weights.append(cmd.c_a[1])
    assert weights == sorted(weights)
    assert weights[-1] == pytest.approx(cfg.c_a_max)
    assert weights[0] < 1e-6


def test_avoidance_turns_the_lower_priority_uav_away() -> None:
    cfg = UavGuidanceConfig(altitude_layer_m=0.0)
    p = GuidanceParams.from_config(cfg, AF)
    states = np.array(
        [_state(0.0, 0.0, 1000.0, 150.0, 0.0), _state(1500.0, 20.0, 1000.0, 150.0, 180.0)]
    )
    cmd = guide_uavs(states, np.array([50000.0, 0.0]), np.zeros(2), p)
    assert cmd.avoided[1] == 0
    assert cmd.vel_ned_m_s[1, 1] > 0.0  # pushed further east, away from UAV 0's track


def test_commands_never_below_v_min_and_within_the_flight_path_limit() -> None:
    rng = np.random.default_rng(0)
    m = 50
    states = np.column_stack(
        [
            rng.uniform(100.0, 200.0, m),
            rng.uniform(-0.3, 0.3, m),
            rng.uniform(-math.pi, math.pi, m),
            rng.uniform(-3000.0, 3000.0, (m, 2)),
            -rng.uniform(500.0, 2000.0, m),
        ]
    )
    cmd = guide_uavs(states, rng.normal(0.0, 100.0, 2), np.array([25.0, 0.0]), P)
    assert np.all(cmd.speed_m_s >= AF.v_min_m_s)
    assert np.all(cmd.speed_m_s <= AF.v_max_m_s)
    assert np.all(np.abs(cmd.gamma_rad) <= math.radians(AF.flight_path_max_deg) + 1e-12)
    np.testing.assert_allclose(np.linalg.norm(cmd.vel_ned_m_s, axis=-1), cmd.speed_m_s)


def test_ideal_tracking_converges_onto_the_circle_around_a_moving_centre() -> None:
    """Kinematic closed loop (velocity = command): the field's limit cycle is r_circle."""
    state = np.array([_state(3000.0, -2000.0, 1000.0, 150.0, 0.0)])
    centre, vc, dt = np.zeros(2), np.array([17.7, 17.7]), 0.1
    radii = []
    for k in range(3000):
        cmd = guide_uavs(state, centre, vc, P)
        state[0, :3] = [cmd.speed_m_s[0], cmd.gamma_rad[0], cmd.chi_rad[0]]
        state[0, 3:6] += dt * ned_velocity(state)[0]
        centre = centre + vc * dt
        if k > 2000:
            radii.append(np.linalg.norm(state[0, 3:5] - centre))
    # within 2 %: the explicit 0.1 s step cuts 13 m chords of the 382 m circle
    assert np.min(radii) == pytest.approx(R, rel=0.02)
    assert np.max(radii) == pytest.approx(R, rel=0.02)


def test_circle_speed_outside_the_envelope_is_rejected() -> None:
    with pytest.raises(ValueError, match="circle_speed_m_s"):
        GuidanceParams.from_config(UavGuidanceConfig(circle_speed_m_s=90.0), AF)

"""Velocity-vector autopilot (6.23-6.26 with the README's errata): inversion, limits, tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.vehicles import G_M_S2, UavAirframe
from vehicles_sim.autopilot import (
    ned_velocity_to_vector,
    turn_rate_limit_rad_s,
    vector_to_ned_velocity,
    velocity_vector_control,
)
from vehicles_sim.dynamics import UavParams, step_uav, uav_derivatives
from vehicles_sim.dynamics.uav import CHI, EAST, GAMMA, NORTH, V


@pytest.fixture
def params() -> UavParams:
    return UavParams.from_airframes([UavAirframe()] * 3)


def test_unsaturated_command_gives_exactly_the_6_23_rates(params: UavParams) -> None:
    state = np.array(
        [
            [150.0, 0.02, 0.3, 0, 0, -1000],
            [130.0, -0.01, -1.0, 0, 0, -900],
            [170.0, 0.0, 3.0, 0, 0, -1200],
        ]
    )
    v_c = state[:, V] + np.array([2.0, -1.5, 0.5])
    gamma_c = state[:, GAMMA] + np.array([0.1, 0.05, -0.05])
    chi_c = state[:, CHI] + np.array([0.1, -0.2, 0.25])
    t, n, mu = velocity_vector_control(state, v_c, gamma_c, chi_c, params)
    d = uav_derivatives(state, t, n, mu, params)
    np.testing.assert_allclose(d[:, V], 1.0 * (v_c - state[:, V]), rtol=1e-9)
    np.testing.assert_allclose(d[:, GAMMA], 0.2 * (gamma_c - state[:, GAMMA]), rtol=1e-9)
    chi_err = (chi_c - state[:, CHI] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(d[:, CHI], 1.0 * chi_err, rtol=1e-9)


def test_heading_error_wraps_the_short_way(params: UavParams) -> None:
    state = np.array([[150.0, 0.0, math.radians(179.0), 0, 0, -1000]] * 3)
    chi_c = np.full(3, math.radians(-179.0))
    _, _n, mu = velocity_vector_control(state, np.full(3, 150.0), np.zeros(3), chi_c, params)
    assert np.all(mu > 0.0)  # a 2-degree right turn, not a 358-degree left one


def test_commands_respect_every_limit(params: UavParams) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        state = np.column_stack(
            [
                rng.uniform(100, 200, 3),
                rng.uniform(-0.3, 0.3, 3),
                rng.uniform(-np.pi, np.pi, 3),
                np.zeros(3),
                np.zeros(3),
                np.full(3, -1000.0),
            ]
        )
        t, n, mu = velocity_vector_control(
            state,
            rng.uniform(0, 400, 3),
            rng.uniform(-1.5, 1.5, 3),
            rng.uniform(-np.pi, np.pi, 3),
            params,
        )
        assert np.all((t >= 0) & (t <= params.thrust_max_n))
        assert np.all((n >= 0) & (n <= params.load_factor_max + 1e-12))
        assert np.all(np.abs(mu) <= params.bank_max_rad + 1e-12)
        chi_dot = uav_derivatives(state, t, n, mu, params)[:, CHI]
        assert np.all(np.abs(chi_dot) <= turn_rate_limit_rad_s(state, params) + 1e-9)


def test_tracks_a_commanded_vector_and_never_turns_tighter_than_allowed(
    params: UavParams,
) -> None:
    state = np.array([[150.0, 0.0, 0.0, 0, 0, -1000]] * 3)
    v_c = np.array([180.0, 120.0, 250.0])  # the last is above v_max: clipped to 200
    chi_c = np.array([math.pi / 2, -math.pi / 2, math.pi - 0.01])
    gamma_c = np.array([0.1, -0.05, 0.0])
    x = state
    dt = 0.02
    for _ in range(int(60 / dt)):
        t, n, mu = velocity_vector_control(x, v_c, gamma_c, chi_c, params)
        chi_dot = uav_derivatives(x, t, n, mu, params)[:, CHI]
        radius = x[:, V] * np.cos(x[:, GAMMA]) / np.maximum(np.abs(chi_dot), 1e-12)
        floor = x[:, V] * np.cos(x[:, GAMMA]) / turn_rate_limit_rad_s(x, params)
        assert np.all(radius >= floor * (1 - 1e-9))
        # physical floor: n sin(mu) <= n_max, and the autopilot's heading-rate limit
        hv = x[:, V] * np.cos(x[:, GAMMA])
        assert np.all(radius >= hv**2 / (G_M_S2 * 7.0) * (1 - 1e-9))
        assert np.all(radius >= hv / (math.pi / 9) * (1 - 1e-9))
        x = step_uav(x, t, n, mu, dt, params)
    np.testing.assert_allclose(x[:, V], [180.0, 120.0, 200.0], atol=0.05)
    np.testing.assert_allclose(x[:, CHI], chi_c, atol=1e-3)
    np.testing.assert_allclose(x[:, GAMMA], [0.1, -0.05, 0.0], atol=2e-3)


def test_turn_radius_floor_tightens_the_bank_limit() -> None:
    frame = UavAirframe(v_min_m_s=80.0, v_max_m_s=120.0, turn_radius_min_m=2000.0)
    params = UavParams.from_airframes([frame])
    x = np.array([[100.0, 0.0, 0.0, 0.0, 0.0, -1000.0]])
    dt = 0.05
    pts = []
    for _ in range(int(200 / dt)):
        t, n, mu = velocity_vector_control(x, np.array([100.0]), np.zeros(1), x[:, CHI] + 1, params)
        assert abs(math.tan(mu[0])) <= 100.0**2 / (G_M_S2 * 2000.0) * 1.02
        x = step_uav(x, t, n, mu, dt, params)
        pts.append((x[0, NORTH], x[0, EAST]))
    pts = np.array(pts)
    # a full circle flown at the limit: diameter of the track is 2 R_min
    extent = pts[:, 1].max() - pts[:, 1].min()
    assert extent == pytest.approx(4000.0, rel=0.02)


def test_velocity_vector_round_trip() -> None:
    rng = np.random.default_rng(0)
    v = rng.normal(size=(20, 3)) * 50
    speed, gamma, chi = ned_velocity_to_vector(v)
    np.testing.assert_allclose(vector_to_ned_velocity(speed, gamma, chi), v, atol=1e-9)
    s, g, c = ned_velocity_to_vector(np.array([[0.0, 10.0, -10.0]]))
    assert s[0] == pytest.approx(math.sqrt(200))
    assert g[0] == pytest.approx(math.pi / 4)
    assert c[0] == pytest.approx(math.pi / 2)

"""Dynamics against closed-form answers: double integrator, drag polar, coordinated turns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.vehicles import G_M_S2, UavAirframe
from vehicles_sim.dynamics import UavParams, drag_n, step_uav, step_ugv, uav_derivatives
from vehicles_sim.dynamics.uav import CHI, DOWN, EAST, GAMMA, NORTH, V


def test_ugv_constant_acceleration_matches_closed_form() -> None:
    pos = np.array([[0.0, 0.0], [10.0, -5.0]])
    vel = np.array([[1.0, 2.0], [-3.0, 0.5]])
    acc = np.array([[0.5, -0.25], [1.0, 1.0]])
    dt, steps = 0.02, 150
    p, v = pos, vel
    for _ in range(steps):
        p, v = step_ugv(p, v, acc, dt, 10.0, 40.0)
    t = dt * steps
    np.testing.assert_allclose(p, pos + vel * t + 0.5 * acc * t * t, atol=1e-9)
    np.testing.assert_allclose(v, vel + acc * t, atol=1e-12)


def test_ugv_accel_and_speed_limits_per_vehicle() -> None:
    pos = np.zeros((2, 2))
    vel = np.zeros((2, 2))
    acc = np.array([[30.0, 40.0], [0.0, -100.0]])  # norms 50 and 100
    a_max = np.array([10.0, 2.0])
    v_max = np.array([40.0, 5.0])
    p, v = pos, vel
    p, v = step_ugv(p, v, acc, 0.1, a_max, v_max)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), [1.0, 0.2])
    np.testing.assert_allclose(v[0] / np.linalg.norm(v[0]), [0.6, 0.8])
    speeds = []
    for _ in range(100):
        p, v = step_ugv(p, v, acc, 0.1, a_max, v_max)
        speeds.append(np.linalg.norm(v, axis=1))
    speeds = np.array(speeds)
    assert np.all(speeds <= v_max + 1e-9)
    np.testing.assert_allclose(speeds[-1], v_max)


def test_ugv_does_not_modify_inputs() -> None:
    pos, vel, acc = np.ones((3, 2)), np.ones((3, 2)), np.ones((3, 2))
    step_ugv(pos, vel, acc, 0.1, 10.0, 40.0)
    assert np.all(pos == 1.0) and np.all(vel == 1.0)


@pytest.fixture
def params() -> UavParams:
    return UavParams.from_airframes([UavAirframe(), UavAirframe(mass_kg=10000.0)])


def test_weight_is_newtons_and_drag_has_rho(params: UavParams) -> None:
    np.testing.assert_allclose(params.weight_n, [14400.0 * G_M_S2, 10000.0 * G_M_S2])
    v, n = np.array([150.0, 120.0]), np.array([1.0, 2.0])
    rho, s, w = 1.25, 30.0, params.weight_n
    expected = 0.5 * rho * v**2 * s * 0.02 + 2 * 0.1 * n**2 * w**2 / (rho * v**2 * s)
    np.testing.assert_allclose(drag_n(v, n, params), expected)


def test_derivatives_match_equation_6_2(params: UavParams) -> None:
    state = np.array([[150.0, 0.1, 0.3, 0.0, 0.0, -1000.0], [120.0, -0.05, -2.0, 5, 6, -800]])
    t, n, mu = np.array([60e3, 30e3]), np.array([1.5, 1.1]), np.array([0.4, -0.2])
    d = uav_derivatives(state, t, n, mu, params)
    v, gam, chi = state[:, V], state[:, GAMMA], state[:, CHI]
    g, w = G_M_S2, params.weight_n
    np.testing.assert_allclose(d[:, V], g * ((t - drag_n(v, n, params)) / w - np.sin(gam)))
    np.testing.assert_allclose(d[:, GAMMA], g / v * (n * np.cos(mu) - np.cos(gam)))
    np.testing.assert_allclose(d[:, CHI], g * n * np.sin(mu) / (v * np.cos(gam)))
    np.testing.assert_allclose(d[:, NORTH], v * np.cos(gam) * np.cos(chi))
    np.testing.assert_allclose(d[:, EAST], v * np.cos(gam) * np.sin(chi))
    np.testing.assert_allclose(d[:, DOWN], -v * np.sin(gam))


def test_thrust_equal_drag_holds_straight_level_flight(params: UavParams) -> None:
    state = np.array([[150.0, 0.0, 0.7, 0.0, 0.0, -1000.0], [180.0, 0.0, -1.0, 0.0, 0.0, -500.0]])
    ones, zeros = np.ones(2), np.zeros(2)
    thrust = drag_n(state[:, V], ones, params)
    x = state
    for _ in range(500):
        x = step_uav(x, thrust, ones, zeros, 0.02, params)
    t = 10.0
    np.testing.assert_allclose(x[:, V], state[:, V], rtol=1e-9)
    np.testing.assert_allclose(x[:, GAMMA], 0.0, atol=1e-9)
    np.testing.assert_allclose(x[:, NORTH], state[:, V] * t * np.cos(state[:, CHI]), rtol=1e-9)
    np.testing.assert_allclose(x[:, EAST], state[:, V] * t * np.sin(state[:, CHI]), rtol=1e-9)


@pytest.mark.parametrize("n_load", [1.5, 3.0, 4.5])
def test_steady_coordinated_turn_radius(params: UavParams, n_load: float) -> None:
    v0 = 150.0
    mu = math.acos(1.0 / n_load)  # n cos(mu) = 1 keeps gamma = 0
    state = np.array([[v0, 0.0, 0.0, 0.0, 0.0, -1000.0]] * 2)
    n = np.full(2, n_load)
    thrust = drag_n(state[:, V], n, params)
    x = state
    north, east = [], []
    for _ in range(3000):
        x = step_uav(x, thrust, n, np.full(2, mu), 0.01, params)
        north.append(x[0, NORTH])
        east.append(x[0, EAST])
    radius = v0**2 / (G_M_S2 * math.sqrt(n_load**2 - 1.0))
    # Starting at the origin heading north and turning right, the circle's centre is (0, R).
    dist = np.hypot(np.array(north), np.array(east) - radius)
    np.testing.assert_allclose(dist, radius, rtol=1e-6)
    np.testing.assert_allclose(x[:, V], v0, rtol=1e-9)


def test_rk4_is_fourth_order(params: UavParams) -> None:
    state = np.array([[150.0, 0.05, 0.0, 0.0, 0.0, -1000.0]] * 2)
    t, n, mu = np.full(2, 50e3), np.full(2, 2.0), np.full(2, 0.6)

    def run(dt: float) -> np.ndarray:
        x = state
        for _ in range(round(4.0 / dt)):
            x = step_uav(x, t, n, mu, dt, params, clamp_airspeed=False)
        return x

    ref = run(0.0025)
    e1 = np.abs(run(0.04) - ref).max()
    e2 = np.abs(run(0.02) - ref).max()
    assert 10.0 < e1 / e2 < 22.0


def test_inputs_clipped_to_airframe_limits(params: UavParams) -> None:
    state = np.array([[150.0, 0.0, 0.0, 0.0, 0.0, -1000.0]] * 2)
    huge = step_uav(state, np.full(2, 1e9), np.full(2, 50.0), np.full(2, 1.5), 0.01, params)
    limited = step_uav(
        state,
        params.thrust_max_n,
        params.load_factor_max,
        params.bank_max_rad,
        0.01,
        params,
    )
    np.testing.assert_allclose(huge, limited)


def test_airspeed_never_below_v_min(params: UavParams) -> None:
    state = np.array([[105.0, 0.3, 0.0, 0.0, 0.0, -1000.0]] * 2)
    x = state
    for _ in range(500):
        x = step_uav(x, np.zeros(2), np.ones(2), np.zeros(2), 0.02, params)
        assert np.all(x[:, V] >= params.v_min_m_s)

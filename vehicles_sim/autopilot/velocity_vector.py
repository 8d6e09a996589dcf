"""Velocity-vector autopilot (6.23-6.26): (v_c, gamma_c, chi_c) -> thrust, load factor, bank.

Errata (README), implementing the chapter's intent:
- (6.23) is read as the *state* tracking the command: v_dot = omega_v (v_c - v),
  gamma_dot = omega_gamma (gamma_c - gamma), chi_dot = omega_chi (chi_c - chi), with gamma the
  flight-path angle and mu the bank angle; the angle rates are limited to gamma_rate_max /
  chi_rate_max (section 6.2.4) and the heading error is wrapped to [-pi, pi).
- (6.25)/(6.26) lack a /g in the gamma term: inverting (6.2) gives n cos mu = v gamma_dot / g +
  cos gamma and n sin mu = v cos gamma chi_dot / g, so n = hypot(.,.) and mu = atan2(., .).
Limits are then applied in this order: no inverted flight (n cos mu >= 0), the turn radius floor
`turn_radius_min_m` (|chi_dot| <= v cos gamma / R_min, i.e. the bank limit tightened at the current
speed), |mu| <= bank_max, n <= n_max (turn authority is given up before climb authority), and
T = D(n) + W (v_dot / g + sin gamma) clipped to [0, T_max] (6.24). v_c is clipped to [v_min, v_max]
so a fixed wing is never asked to slow below v_min, and gamma_c to +-flight_path_max.
"""

from __future__ import annotations

import numpy as np

from gcs.domain.angles import wrap_pi
from vehicles_sim.dynamics.uav import CHI, GAMMA, UavParams, V, drag_n, fast_clip


def ned_velocity_to_vector(v_ned_m_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N, 3) NED velocity -> (speed, flight-path angle gamma (>0 climbs), compass heading chi)."""
    vel = np.atleast_2d(np.asarray(v_ned_m_s, dtype=float))
    horiz = np.hypot(vel[:, 0], vel[:, 1])
    speed = np.sqrt(horiz * horiz + vel[:, 2] * vel[:, 2])
    gamma = np.arctan2(-vel[:, 2], horiz)
    chi = np.arctan2(vel[:, 1], vel[:, 0])
    return speed, gamma, chi


def vector_to_ned_velocity(
    speed_m_s: np.ndarray, gamma_rad: np.ndarray, chi_rad: np.ndarray
) -> np.ndarray:
    """Inverse of `ned_velocity_to_vector`: (N, 3) NED velocity."""
    cos_g = np.cos(gamma_rad)
    return np.stack(
        [
            speed_m_s * cos_g * np.cos(chi_rad),
            speed_m_s * cos_g * np.sin(chi_rad),
            -speed_m_s * np.sin(gamma_rad),
        ],
        axis=-1,
    )


def turn_rate_limit_rad_s(state: np.ndarray, params: UavParams) -> np.ndarray:
    """An upper bound on the |chi_dot| the autopilot can command at the current state.

    chi_dot = g n sin(mu) / (v cos gamma) <= g n_max sin(bank_max) / (v cos gamma); also the
    rate limit chi_rate_max and, where the airframe sets one, v cos(gamma) / R_min.
    """
    g = params.g_m_s2
    v = np.maximum(state[:, V], 1.0)
    cos_g = np.maximum(np.cos(state[:, GAMMA]), 1e-6)
    lim = np.minimum(
        params.chi_rate_max_rad_s,
        g * params.load_factor_max * np.sin(params.bank_max_rad) / (v * cos_g),
    )
    r_min = params.turn_radius_min_m
    has_r = ~np.isnan(r_min)
    radius_lim = np.where(has_r, v * cos_g / np.where(has_r, r_min, 1.0), np.inf)
    return np.minimum(lim, radius_lim)


def velocity_vector_control(
    state: np.ndarray,
    v_c: np.ndarray,
    gamma_c: np.ndarray,
    chi_c: np.ndarray,
    params: UavParams,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thrust (N), load factor and bank (rad) that make (v, gamma, chi) track the command.

    Vectorized over (N, 6) states; every output already respects the airframe limits.
    """
    g = params.g_m_s2
    v = np.maximum(state[:, V], 1.0)
    gamma = state[:, GAMMA]
    chi = state[:, CHI]
    cos_g, sin_g = np.cos(gamma), np.sin(gamma)

    v_cmd = fast_clip(np.asarray(v_c, dtype=float), params.v_min_m_s, params.v_max_m_s)
    g_cmd = fast_clip(
        np.asarray(gamma_c, dtype=float), -params.flight_path_max_rad, params.flight_path_max_rad
    )
    gamma_dot = fast_clip(
        params.omega_gamma_1_s * (g_cmd - gamma),
        -params.gamma_rate_max_rad_s,
        params.gamma_rate_max_rad_s,
    )
    chi_dot = fast_clip(
        params.omega_chi_1_s * wrap_pi(np.asarray(chi_c, dtype=float) - chi),
        -params.chi_rate_max_rad_s,
        params.chi_rate_max_rad_s,
    )
    r_min = params.turn_radius_min_m
    has_r = ~np.isnan(r_min)
    if np.any(has_r):
        radius_rate = v * cos_g / np.where(has_r, r_min, 1.0)
        chi_dot = np.where(has_r, fast_clip(chi_dot, -radius_rate, radius_rate), chi_dot)

    a = np.maximum(v * gamma_dot / g + cos_g, 0.0)  # n cos(mu): no inverted flight
    b = v * cos_g * chi_dot / g  # n sin(mu)
    b_bank = a * np.tan(params.bank_max_rad)
    b = fast_clip(b, -b_bank, b_bank)
    n_max = params.load_factor_max
    a = np.minimum(a, n_max)
    b_load = np.sqrt(np.maximum(n_max * n_max - a * a, 0.0))
    b = fast_clip(b, -b_load, b_load)
    n = np.hypot(a, b)
    mu = np.arctan2(b, a)

    v_dot = params.omega_v_1_s * (v_cmd - v)
    w = params.weight_n
    thrust = drag_n(v, n, params) + w * (v_dot / g + sin_g)
    thrust = fast_clip(thrust, 0.0, params.thrust_max_n)
    return thrust, n, mu

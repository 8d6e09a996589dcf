"""Guidance laws, vectorized: what velocity vector (UAV) or acceleration (rover) to command.

UAV laws return the (v_c, gamma_c, chi_c) triple fed to the velocity-vector loop; rover laws
return a horizontal acceleration command for the double integrator.
"""

from __future__ import annotations

import numpy as np

from gcs.domain.angles import wrap_pi
from vehicles_sim.dynamics.uav import CHI, DOWN, EAST, NORTH, V, fast_clip
from vehicles_sim.dynamics.ugv import clip_norm

ALT_GAIN_1_S = 0.08  # vertical speed per metre of altitude error (slower than omega_gamma = 0.2)
ORBIT_GAIN = 1.5  # stiffness of the loiter vector field (Nelson et al. 2007)


def climb_gamma(
    state: np.ndarray, alt_target_m: np.ndarray, flight_path_max_rad: np.ndarray
) -> np.ndarray:
    """Flight-path angle that closes an altitude error with a first-order vertical-speed law."""
    alt = -state[:, DOWN]
    v = np.maximum(state[:, V], 1.0)
    vs = ALT_GAIN_1_S * (alt_target_m - alt)
    s = fast_clip(vs / v, -np.sin(flight_path_max_rad), np.sin(flight_path_max_rad))
    return np.arcsin(s)


def orbit_heading(
    state: np.ndarray, centre_ne_m: np.ndarray, radius_m: np.ndarray, clockwise: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Vector-field heading that converges onto a circle; also the horizontal distance to centre.

    chi_d = phi + lambda (pi/2 + atan(k (d - r) / r)), phi the bearing centre->vehicle and lambda
    = +1 clockwise. Far away it points at the centre, on the circle it is tangent, so one law
    serves go-to and loiter.
    """
    dn = state[:, NORTH] - centre_ne_m[:, 0]
    de = state[:, EAST] - centre_ne_m[:, 1]
    d = np.hypot(dn, de)
    phi = np.arctan2(de, dn)
    lam = np.where(clockwise, 1.0, -1.0)
    r = np.maximum(radius_m, 1.0)
    chi = phi + lam * (0.5 * np.pi + np.arctan(ORBIT_GAIN * (d - r) / r))
    return wrap_pi(chi), d


def uav_orbit(
    state: np.ndarray,
    centre_ne_m: np.ndarray,
    radius_m: np.ndarray,
    alt_m: np.ndarray,
    speed_m_s: np.ndarray,
    clockwise: np.ndarray,
    flight_path_max_rad: np.ndarray,
    centre_vel_ne_m_s: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Circle (or fly to and then circle) a possibly moving centre at a given altitude.

    A moving centre's velocity is added to the field's air velocity (feed-forward), so the
    orbit follows the centre instead of drifting behind it.
    """
    chi_f, _ = orbit_heading(state, centre_ne_m, radius_m, clockwise)
    vn = speed_m_s * np.cos(chi_f)
    ve = speed_m_s * np.sin(chi_f)
    if centre_vel_ne_m_s is not None:
        vn = vn + centre_vel_ne_m_s[:, 0]
        ve = ve + centre_vel_ne_m_s[:, 1]
    chi_c = np.arctan2(ve, vn)
    v_c = np.hypot(vn, ve)
    return v_c, climb_gamma(state, alt_m, flight_path_max_rad), chi_c


def uav_goto(
    state: np.ndarray,
    target_ne_m: np.ndarray,
    alt_m: np.ndarray,
    speed_m_s: np.ndarray,
    flight_path_max_rad: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Head straight for a point; returns (v_c, gamma_c, chi_c, horizontal distance)."""
    dn = target_ne_m[:, 0] - state[:, NORTH]
    de = target_ne_m[:, 1] - state[:, EAST]
    d = np.hypot(dn, de)
    chi_c = np.where(d > 1e-3, np.arctan2(de, dn), state[:, CHI])
    return speed_m_s, climb_gamma(state, alt_m, flight_path_max_rad), chi_c, d


def uav_velocity(
    state: np.ndarray, vel_ned_m_s: np.ndarray, flight_path_max_rad: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Track a NED velocity setpoint: speed = |v_sp|, heading of its horizontal part.

    The vertical part is tracked as a vertical speed at the actual airspeed
    (gamma_c = asin(-vz / v)), which stays right when the autopilot raises |v_sp| to v_min; a
    setpoint with (almost) no horizontal part keeps the current heading.
    """
    vel = np.asarray(vel_ned_m_s, dtype=float)
    horiz = np.hypot(vel[:, 0], vel[:, 1])
    chi_c = np.where(horiz > 1.0, np.arctan2(vel[:, 1], vel[:, 0]), state[:, CHI])
    v_c = np.linalg.norm(vel, axis=1)
    v = np.maximum(state[:, V], 1.0)
    s = fast_clip(-vel[:, 2] / v, -np.sin(flight_path_max_rad), np.sin(flight_path_max_rad))
    return v_c, np.arcsin(s), chi_c


def rover_velocity_accel(
    vel_ne_m_s: np.ndarray,
    vel_sp_ne_m_s: np.ndarray,
    dt_s: float,
    accel_ff_ne_m_s2: np.ndarray | float,
) -> np.ndarray:
    """Dead-beat velocity tracking: reach the setpoint in one step if the accel limit allows."""
    return (vel_sp_ne_m_s - vel_ne_m_s) / dt_s + accel_ff_ne_m_s2


def rover_brake_accel(vel_ne_m_s: np.ndarray, dt_s: float) -> np.ndarray:
    """Stop as fast as the accel limit allows (the dynamics clip the norm)."""
    return -vel_ne_m_s / dt_s


def rover_goto_accel(
    pos_ne_m: np.ndarray,
    vel_ne_m_s: np.ndarray,
    target_ne_m: np.ndarray,
    cruise_m_s: np.ndarray,
    accel_max_m_s2: np.ndarray,
    dt_s: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Drive to a point and stop on it: speed min(cruise, sqrt(a d)) toward it (brakes at a/2).

    Returns (acceleration command, distance to target).
    """
    delta = target_ne_m - pos_ne_m
    d = np.linalg.norm(delta, axis=1)
    speed = np.minimum(cruise_m_s, np.sqrt(accel_max_m_s2 * d))
    unit = delta / np.maximum(d, 1e-9)[:, None]
    vel_sp = unit * speed[:, None]
    vel_sp = clip_norm(vel_sp, np.maximum(d / dt_s, 0.0))
    return (vel_sp - vel_ne_m_s) / dt_s, d

"""UAV velocity-vector guidance over the UGV group (6.28, 6.29, the two cases of 6.2.3).

v_c = c_a v_a + (1 - c_a) v_tc for each UAV, converted to a commanded (v, gamma, chi) that the
autopilot turns into (T, n, mu) by 6.23-6.26. State rows are [v, gamma, chi, north, east, down]
(gamma flight-path angle, chi compass heading, z down), as in vehicles_sim.

- Track vector v_tc: case 1 (horizontal distance > 3 r_circle, r_circle = v_min / omega_circle):
  head for the centre at the current speed plus a little; case 2: circle the centre at r_circle
  *in the frame moving with it* (a Lyapunov guidance vector field), with the relative speed
  chosen so the airspeed is `circle_speed_m_s` (default 1.1 v_min) -- so the UAV both circles
  over and follows the UGVs, and never flies below v_min. The chapter's case 2 is prose only.
- Altitude layers: UAV of priority rank k holds altitude_base + k * altitude_layer (vertical
  speed (h_c - h) / altitude_time_constant within the flight-path limit).
- Avoidance v_a (priority rule: a UAV avoids every higher-priority one, lower index): magnitude
  the mean speed of the two, direction the miss vector at the closest approach within
  `lookahead_s` (the chapter: "pointing to UAV_i", i.e. away from UAV_j).
- Erratum (6.29): exp(|d - d_avoid| / sigma_a) >= 1 contradicts 0 < c_a < 1. We use
  c_a = c_a_max exp(-max(0, d_cpa - d_avoid) / sigma_a) with d_cpa the predicted closest
  approach: in (0, 1), growing as the distance falls toward d_avoid, and looking ahead because
  a 30 m activation at 100-200 m/s is 0.2 s of warning (it left 6.5 m separations).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import UavGuidanceConfig
from gcs.config.vehicles import UavAirframe

Array = NDArray[np.float64]


@dataclass(frozen=True)
class GuidanceParams:
    """Guidance constants for one fleet (one airframe type)."""

    v_min_m_s: float
    v_max_m_s: float
    gamma_max_rad: float
    r_circle_m: float
    circle_speed_m_s: float
    goto_speed_increase_m_s: float
    altitude_base_m: float
    altitude_layer_m: float
    altitude_time_constant_s: float
    d_avoid_m: float
    sigma_a_m: float
    c_a_max: float
    lookahead_s: float

    @classmethod
    def from_config(cls, cfg: UavGuidanceConfig, airframe: UavAirframe) -> GuidanceParams:
        """From the scenario's flocking.uav section and the fleet's airframe."""
        v_min = airframe.v_min_m_s
        circle = cfg.circle_speed_m_s if cfg.circle_speed_m_s is not None else 1.1 * v_min
        if not v_min <= circle <= airframe.v_max_m_s:
            raise ValueError(
                f"flocking.uav.circle_speed_m_s ({circle}) must lie in "
                f"[v_min {v_min}, v_max {airframe.v_max_m_s}]"
            )
        return cls(
            v_min_m_s=v_min,
            v_max_m_s=airframe.v_max_m_s,
            gamma_max_rad=np.deg2rad(airframe.flight_path_max_deg),
            r_circle_m=v_min / cfg.omega_circle_rad_s,
            circle_speed_m_s=circle,
            goto_speed_increase_m_s=cfg.goto_speed_increase_m_s,
            altitude_base_m=cfg.altitude_base_m,
            altitude_layer_m=cfg.altitude_layer_m,
            altitude_time_constant_s=cfg.altitude_time_constant_s,
            d_avoid_m=cfg.d_avoid_m,
            sigma_a_m=cfg.sigma_a_m,
            c_a_max=cfg.c_a_max,
            lookahead_s=cfg.lookahead_s,
        )


@dataclass(frozen=True)
class UavCommand:
    """Per-UAV velocity-vector command and what produced it."""

    speed_m_s: Array
    gamma_rad: Array
    chi_rad: Array
    vel_ned_m_s: Array
    c_a: Array
    case: NDArray[np.int64]
    avoided: NDArray[np.int64]


def ned_velocity(state: Array) -> Array:
    """(M, 3) NED velocity of UAV states [v, gamma, chi, n, e, d] (6.2's kinematics)."""
    v, gamma, chi = state[:, 0], state[:, 1], state[:, 2]
    return np.stack(
        [v * np.cos(gamma) * np.cos(chi), v * np.cos(gamma) * np.sin(chi), -v * np.sin(gamma)],
        axis=-1,
    )


def track_vector(
    state: Array, centre_pos_ne_m: Array, centre_vel_ne_m_s: Array, rank: Array, p: GuidanceParams
) -> tuple[Array, NDArray[np.int64]]:
    """v_tc (M, 3) NED and the case (1 go to, 2 circle) for each UAV."""
    pos_h = state[:, 3:5]
    e = pos_h - centre_pos_ne_m
    dist = np.sqrt(np.sum(e * e, axis=-1))
    unit = e / np.maximum(dist, 1e-9)[:, None]
    unit[dist < 1e-9] = (1.0, 0.0)
    r = p.r_circle_m
    far = dist > 3.0 * r
    # Case 1: toward the centre, current speed plus a little.
    v1 = np.clip(state[:, 0] + p.goto_speed_increase_m_s, p.v_min_m_s, p.v_max_m_s)
    horiz1 = -unit * v1[:, None]
    # Case 2: Lyapunov vector field to the circle of radius r in the centre's frame; all UAVs
    # circle the same way (tangent (-e_east, e_north): clockwise seen from above).
    d2, r2 = dist * dist, r * r
    radial = -(d2 - r2) / (d2 + r2)
    tangential = 2.0 * dist * r / (d2 + r2)
    tangent = np.stack([-unit[:, 1], unit[:, 0]], axis=-1)
    direction = radial[:, None] * unit + tangential[:, None] * tangent
    vc = np.broadcast_to(centre_vel_ne_m_s, direction.shape)
    speed = max(p.circle_speed_m_s, float(np.max(np.linalg.norm(vc, axis=-1), initial=0.0)) + 1.0)
    proj = np.sum(vc * direction, axis=-1)
    rel = -proj + np.sqrt(np.maximum(proj * proj - np.sum(vc * vc, axis=-1) + speed * speed, 0.0))
    horiz2 = vc + rel[:, None] * direction
    horiz = np.where(far[:, None], horiz1, horiz2)
    # Altitude layer by rank.
    alt = -state[:, 5]
    alt_cmd = p.altitude_base_m + p.altitude_layer_m * rank
    h_speed = np.sqrt(np.sum(horiz * horiz, axis=-1))
    climb_max = h_speed * np.tan(p.gamma_max_rad)
    climb = np.clip((alt_cmd - alt) / p.altitude_time_constant_s, -climb_max, climb_max)
    v_tc = np.concatenate([horiz, -climb[:, None]], axis=-1)
    return v_tc, np.where(far, 1, 2).astype(np.int64)


def avoidance_vector(
    state: Array, priority: Array, p: GuidanceParams
) -> tuple[Array, Array, NDArray[np.int64]]:
    """v_a (M, 3), c_a (M,) and the UAV avoided (-1: none) by the priority rule."""
    m = len(state)
    pos = np.concatenate([state[:, 3:5], state[:, 5:6]], axis=-1)
    vel = ned_velocity(state)
    dp = pos[:, None, :] - pos[None, :, :]  # i - j
    dv = vel[:, None, :] - vel[None, :, :]
    dv2 = np.sum(dv * dv, axis=-1)
    t_cpa = np.clip(-np.sum(dp * dv, axis=-1) / np.maximum(dv2, 1e-9), 0.0, p.lookahead_s)
    miss = dp + dv * t_cpa[..., None]
    d_cpa = np.sqrt(np.sum(miss * miss, axis=-1))
    weight = p.c_a_max * np.exp(-np.maximum(d_cpa - p.d_avoid_m, 0.0) / p.sigma_a_m)
    higher = priority[None, :] < priority[:, None]  # j outranks i
    weight = np.where(higher, weight, 0.0)
    j = np.argmax(weight, axis=1)
    rows = np.arange(m)
    c_a = weight[rows, j] if m else np.zeros(0)
    avoided = np.where(c_a > 0.0, j, -1).astype(np.int64)
    direction = miss[rows, j]
    norm = np.sqrt(np.sum(direction * direction, axis=-1))
    fallback = dp[rows, j]
    fallback_norm = np.sqrt(np.sum(fallback * fallback, axis=-1))
    use_fb = norm < 1e-6
    direction = np.where(use_fb[:, None], fallback, direction)
    norm = np.where(use_fb, fallback_norm, norm)
    direction = direction / np.maximum(norm, 1e-9)[:, None]
    direction[norm < 1e-9] = (0.0, 0.0, -1.0)  # exactly coincident: climb
    mean_speed = 0.5 * (state[:, 0] + state[j, 0]) if m else np.zeros(0)
    return direction * mean_speed[:, None], c_a, avoided


def guide_uavs(
    state: Array,
    centre_pos_ne_m: Array,
    centre_vel_ne_m_s: Array,
    params: GuidanceParams,
    priority: Array | None = None,
) -> UavCommand:
    """Velocity-vector commands (6.28) for UAV states (M, 6) and per-UAV centres (M, 2)."""
    state = np.asarray(state, dtype=float)
    m = len(state)
    if state.ndim != 2 or state.shape[1] != 6:
        raise ValueError(f"UAV state must be (M, 6) [v, gamma, chi, n, e, d], got {state.shape}")
    cp = np.broadcast_to(np.asarray(centre_pos_ne_m, dtype=float), (m, 2))
    cv = np.broadcast_to(np.asarray(centre_vel_ne_m_s, dtype=float), (m, 2))
    prio = np.arange(m) if priority is None else np.asarray(priority)
    rank = np.argsort(np.argsort(prio, kind="stable"), kind="stable").astype(float)
    v_tc, case = track_vector(state, cp, cv, rank, params)
    v_a, c_a, avoided = avoidance_vector(state, prio, params)
    v_c = c_a[:, None] * v_a + (1.0 - c_a)[:, None] * v_tc
    norm = np.sqrt(np.sum(v_c * v_c, axis=-1))
    fallback = ned_velocity(state)
    v_c = np.where((norm < 1e-6)[:, None], fallback, v_c)
    norm = np.sqrt(np.sum(v_c * v_c, axis=-1))
    speed = np.clip(norm, params.v_min_m_s, params.v_max_m_s)
    gamma = np.clip(
        np.arcsin(np.clip(-v_c[:, 2] / np.maximum(norm, 1e-9), -1.0, 1.0)),
        -params.gamma_max_rad,
        params.gamma_max_rad,
    )
    chi = np.arctan2(v_c[:, 1], v_c[:, 0])
    vel = np.stack(
        [
            speed * np.cos(gamma) * np.cos(chi),
            speed * np.cos(gamma) * np.sin(chi),
            -speed * np.sin(gamma),
        ],
        axis=-1,
    )
    return UavCommand(speed, gamma, chi, vel, c_a, case, avoided)

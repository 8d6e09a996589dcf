"""UGV model (6.1): planar double integrator with the scenario's accel and speed bounds (6.6).

The direct engine and the MAVLink simulator both call `step_ugv`, so its signature is stable.
"""

from __future__ import annotations

import numpy as np


def clip_norm(vec: np.ndarray, max_norm: np.ndarray | float) -> np.ndarray:
    """Scale each row of `vec` (N, k) down so its Euclidean norm is at most `max_norm`."""
    norm = np.linalg.norm(vec, axis=-1, keepdims=True)
    limit = np.asarray(max_norm, dtype=float)
    if limit.ndim == 1:
        limit = limit[:, None]
    scale = np.minimum(1.0, limit / np.maximum(norm, 1e-12))
    return vec * scale


def step_ugv(
    pos_ne_m: np.ndarray,
    vel_ne_m_s: np.ndarray,
    acc_cmd_ne_m_s2: np.ndarray,
    dt_s: float,
    accel_max_m_s2: np.ndarray | float,
    speed_max_m_s: np.ndarray | float,
) -> tuple[np.ndarray, np.ndarray]:
    """Advance every rover by `dt_s` with its commanded acceleration held over the step.

    The acceleration norm is clipped to `accel_max_m_s2` (per vehicle or scalar). Position uses
    the exact constant-acceleration update; when the new speed would exceed `speed_max_m_s` the
    velocity is scaled back onto the limit and the position advances with the mean of the old and
    the limited velocity (trapezoid), so a saturated rover never outruns its speed bound.
    Arrays are (N, 2) north/east; inputs are not modified.
    """
    pos = np.asarray(pos_ne_m, dtype=float)
    vel = np.asarray(vel_ne_m_s, dtype=float)
    acc = clip_norm(np.asarray(acc_cmd_ne_m_s2, dtype=float), accel_max_m_s2)
    vel_free = vel + acc * dt_s
    vel_new = clip_norm(vel_free, speed_max_m_s)
    saturated = np.any(vel_new != vel_free, axis=-1, keepdims=True)
    pos_exact = pos + vel * dt_s + 0.5 * acc * dt_s * dt_s
    pos_trap = pos + 0.5 * (vel + vel_new) * dt_s
    pos_new = np.where(saturated, pos_trap, pos_exact)
    return pos_new, vel_new

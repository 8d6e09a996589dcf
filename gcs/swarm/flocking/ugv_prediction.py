"""Double-integrator prediction (6.1) for piecewise-constant acceleration plans.

States at the cost's sample times are linear in the plan: r(t) = r0 + v0 t + Gr(t) U and
v(t) = v0 + Gv(t) U, exactly (no integration error), which is what makes the RHC cost's
gradient cheap (a transpose of the same matrices).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HorizonModel:
    """K blocks of dt_s, sampled `samples_per_step` times per block (right end points).

    Erratum (6.6): the chapter integrates from t_c to t_c + T_p; the cost runs from now over
    T_p, the quadrature weight of each sample is dt_s / samples_per_step.
    """

    dt_s: float
    steps: int
    samples_per_step: int
    t_s: Array
    weights: Array
    g_pos: Array
    g_vel: Array

    @classmethod
    def build(cls, dt_s: float, steps: int, samples_per_step: int) -> HorizonModel:
        """Sample times (S,), weights (S,), position and velocity gains (S, K)."""
        if dt_s <= 0.0 or steps < 1 or samples_per_step < 1:
            raise ValueError(
                f"HorizonModel needs dt_s > 0, steps >= 1, samples_per_step >= 1; got "
                f"dt_s={dt_s}, steps={steps}, samples_per_step={samples_per_step}"
            )
        n = steps * samples_per_step
        t = dt_s * np.arange(1, n + 1) / samples_per_step
        start = dt_s * np.arange(steps)
        end = start + dt_s
        inside = np.clip(t[:, None] - start[None, :], 0.0, dt_s)
        after = np.maximum(t[:, None] - end[None, :], 0.0)
        g_vel = inside
        g_pos = 0.5 * inside * inside + dt_s * after
        w = np.full(n, dt_s / samples_per_step)
        return cls(dt_s, steps, samples_per_step, t, w, g_pos, g_vel)

    def rollout(self, pos0: Array, vel0: Array, acc: Array) -> tuple[Array, Array]:
        """Positions and velocities (P, S, N, 2) for plans acc (P, K, N, 2)."""
        p, k, n, _ = acc.shape
        flat = acc.reshape(p, k, n * 2)
        dp = (self.g_pos @ flat).reshape(p, -1, n, 2)
        dv = (self.g_vel @ flat).reshape(p, -1, n, 2)
        t = self.t_s[None, :, None, None]
        return pos0 + vel0 * t + dp, vel0 + dv

    def pullback(self, grad_pos: Array, grad_vel: Array) -> Array:
        """Chain rule: gradients at the samples (P, S, N, 2) -> on the plan (P, K, N, 2)."""
        p, s, n, _ = grad_pos.shape
        gp = grad_pos.reshape(p, s, n * 2)
        gv = grad_vel.reshape(p, s, n * 2)
        out = self.g_pos.T @ gp + self.g_vel.T @ gv
        return out.reshape(p, self.steps, n, 2)


def clip_norm(vec: Array, limit: float) -> Array:
    """Scale each vector (last axis) down to at most `limit` in norm."""
    norm = np.sqrt(np.sum(vec * vec, axis=-1, keepdims=True))
    return vec * np.minimum(1.0, limit / np.maximum(norm, 1e-12))


def step_double_integrator(
    pos: Array, vel: Array, acc: Array, dt_s: Array | float, accel_max: float, speed_max: float
) -> tuple[Array, Array]:
    """One exact step with the vehicle's bounds (acceleration and speed norms clipped).

    The control center's model of a rover (vehicles_sim owns the real one, which gcs.swarm
    must not import); dt_s may be per vehicle, shape (N, 1).
    """
    a = clip_norm(acc, accel_max)
    v1 = clip_norm(vel + a * dt_s, speed_max)
    p1 = pos + 0.5 * (vel + v1) * dt_s
    return p1, v1

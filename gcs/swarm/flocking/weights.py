"""The RHC cost's weights and bounds, its smoothed norm, and the same scalars packed for the
compiled kernel (kernels.py reads them by index)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking import kernels
from gcs.swarm.flocking.potentials import PotentialParams

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CostWeights:
    """Weights and bounds of the cost (SI units); see FlockingConfig for their meaning."""

    c1: float
    c2: float
    consensus_weight: float
    consensus_scale_m_s: float | None
    follow_position_scale_m: float | None
    follow_velocity_scale_m_s: float | None
    follow_centroid_weight: float
    effort_weight: float
    speed_penalty_weight: float
    accel_penalty_weight: float
    barrier_weight: float
    safety_distance_m: float
    continuous_barrier: bool
    accel_max_m_s2: float
    speed_max_m_s: float

    @classmethod
    def from_config(
        cls, cfg: FlockingConfig, accel_max_m_s2: float, speed_max_m_s: float
    ) -> CostWeights:
        """The weights of a flocking scenario with the fleet's bounds."""
        return cls(
            c1=cfg.c1,
            c2=cfg.c2,
            consensus_weight=cfg.consensus_weight,
            consensus_scale_m_s=cfg.consensus_scale_m_s,
            follow_position_scale_m=cfg.follow_position_scale_m,
            follow_velocity_scale_m_s=cfg.follow_velocity_scale_m_s,
            follow_centroid_weight=cfg.follow_centroid_weight,
            effort_weight=cfg.effort_weight,
            speed_penalty_weight=cfg.speed_penalty_weight,
            accel_penalty_weight=cfg.accel_penalty_weight,
            barrier_weight=cfg.barrier_weight,
            safety_distance_m=cfg.safety_distance_m,
            continuous_barrier=cfg.continuous_barrier,
            accel_max_m_s2=accel_max_m_s2,
            speed_max_m_s=speed_max_m_s,
        )


def smooth_norm(e: Array, scale: float | None) -> tuple[Array, Array]:
    """q_s(e) over the last axis and dq/de: pseudo-Huber with scale s, or |e|^2/2 if None."""
    sq = e[..., 0] ** 2 + e[..., 1] ** 2 if e.shape[-1] == 2 else np.sum(e * e, axis=-1)
    if scale is None:
        return 0.5 * sq, e
    root = np.sqrt(scale * scale + sq)
    return scale * (root - scale), (scale / root)[..., None] * e


def kernel_params(potential: PotentialParams, w: CostWeights, dt_s: float) -> Array:
    """The scalars of the cost in the order kernels.evaluate reads them."""
    k = kernels
    prm = np.zeros(k.N_PARAMS)

    def scale(v: float | None) -> float:
        return k.NONE if v is None else float(v)

    prm[k.C1], prm[k.C2], prm[k.CONS_W] = w.c1, w.c2, w.consensus_weight
    prm[k.CONS_SCALE] = scale(w.consensus_scale_m_s)
    prm[k.FPOS_SCALE] = scale(w.follow_position_scale_m)
    prm[k.FVEL_SCALE] = scale(w.follow_velocity_scale_m_s)
    prm[k.CENT_W], prm[k.EFFORT_W] = w.follow_centroid_weight, w.effort_weight
    prm[k.SPEED_W], prm[k.ACCEL_W] = w.speed_penalty_weight, w.accel_penalty_weight
    prm[k.BARRIER_W], prm[k.SAFETY] = w.barrier_weight, w.safety_distance_m
    prm[k.CONTINUOUS] = 1.0 if w.continuous_barrier else 0.0
    prm[k.ACCEL_MAX], prm[k.SPEED_MAX], prm[k.DT] = w.accel_max_m_s2, w.speed_max_m_s, dt_s
    prm[k.EPS], prm[k.POT_A], prm[k.POT_B] = potential.epsilon, potential.a, potential.b
    prm[k.POT_C] = abs(potential.a - potential.b) / np.sqrt(4.0 * potential.a * potential.b)
    prm[k.D_SIGMA], prm[k.R_SIGMA], prm[k.POT_H] = (
        potential.d_sigma, potential.r_sigma, potential.h,
    )  # fmt: skip
    prm[k.G_AT_D] = potential.g_at_d
    z0, step, intervals = potential.hermite_grid
    prm[k.TABLE_Z0], prm[k.TABLE_STEP], prm[k.TABLE_N] = z0, step, intervals
    return prm

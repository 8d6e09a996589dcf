"""The baseline the chapter compares against: artificial-potential-field flocking.

Olfati-Saber (2006) algorithm 2 with a virtual leader gamma:
    u_i = g_p sum_j phi_alpha(||r_j - r_i||_sigma) n_ij + g_c sum_j a_ij (v_j - v_i)
          - c1 sigma_1(r_i - r_gamma) - c2 (v_i - v_gamma)
with n_ij = sigma_eps(r_j - r_i) and sigma_1(z) = z / sqrt(1 + ||z||^2).

Erratum (README errata): the chapter gives no gains, and the literal linear navigation
term -c1 (r_i - r_gamma) pulls every agent onto the leader and collapses the flock, so the
bounded sigma_1 feedback of Olfati-Saber is used. Like the RHC it runs in the control center at
the control period (zero-order hold of delta), adds the same barrier below the safety distance
(its own gain), and returns a whole sequence by rolling the law forward on the prediction model,
so the UGV input buffers work the same for both controllers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking.pairs import candidate_pairs
from gcs.swarm.flocking.potentials import PotentialParams, barrier_derivative, sigma_1_vec
from gcs.swarm.flocking.rhc import LeaderPrediction, PlanResult
from gcs.swarm.flocking.ugv_prediction import clip_norm, step_double_integrator

Array = NDArray[np.float64]


def apf_acceleration(
    pos_ne_m: Array,
    vel_ne_m_s: Array,
    leader_pos_ne_m: Array,
    leader_vel_ne_m_s: Array,
    potential: PotentialParams,
    cfg: FlockingConfig,
    pairs: NDArray[np.int64],
) -> Array:
    """Olfati-Saber's control input (N, 2) for all agents (not clipped)."""
    g = cfg.apf
    u = -g.c1 * sigma_1_vec(pos_ne_m - leader_pos_ne_m) - g.c2 * (vel_ne_m_s - leader_vel_ne_m_s)
    if len(pairs) == 0:
        return u
    i, j = pairs[:, 0], pairs[:, 1]
    d = pos_ne_m[j] - pos_ne_m[i]  # r_j - r_i
    sq = np.sum(d * d, axis=-1)
    root = np.sqrt(1.0 + potential.epsilon * sq)
    z = (root - 1.0) / potential.epsilon
    _, ph, adj, _ = potential.pair_profile(z)
    force = (g.potential_gain * ph / root)[:, None] * d  # on i, toward j when stretched
    if g.barrier_gain > 0.0 and cfg.safety_distance_m > 0.0:
        dist = np.sqrt(sq)
        db = barrier_derivative(dist, cfg.safety_distance_m)  # <= 0
        force += (g.barrier_gain * db / np.maximum(dist, 1e-6))[:, None] * d
    force += (g.consensus_gain * adj)[:, None] * (vel_ne_m_s[j] - vel_ne_m_s[i])
    np.add.at(u, i, force)
    np.add.at(u, j, -force)
    return u


class ApfPlanner:
    """APF as a planner: the law at the current state, then rolled forward for the sequence."""

    def __init__(self, cfg: FlockingConfig, accel_max_m_s2: float, speed_max_m_s: float) -> None:
        self.cfg = cfg
        self.accel_max_m_s2 = accel_max_m_s2
        self.speed_max_m_s = speed_max_m_s
        self.potential = PotentialParams.from_config(cfg)
        self.optimizer = "apf"

    def plan(
        self,
        pos_ne_m: Array,
        vel_ne_m_s: Array,
        leader: LeaderPrediction,
        warm_start: Array | None = None,
        steps: int | None = None,
    ) -> PlanResult:
        """Accelerations (K, N, 2): the APF law at each block start of the predicted motion."""
        del warm_start  # a feedback law has no iterate to warm-start
        k = self.cfg.horizon_steps if steps is None else steps
        dt = self.cfg.period_s
        pairs = candidate_pairs(
            pos_ne_m, vel_ne_m_s, self.cfg.range_m, self.cfg.pair_margin_m, k * dt
        )
        lp, lv = leader(dt * np.arange(k))
        pos, vel = np.array(pos_ne_m, dtype=float), np.array(vel_ne_m_s, dtype=float)
        out = np.empty((k, len(pos), 2))
        for step in range(k):
            u = apf_acceleration(pos, vel, lp[step], lv[step], self.potential, self.cfg, pairs)
            out[step] = clip_norm(u, self.accel_max_m_s2)
            pos, vel = step_double_integrator(
                pos, vel, out[step], dt, self.accel_max_m_s2, self.speed_max_m_s
            )
        return PlanResult(out, float("nan"), 0, "apf")

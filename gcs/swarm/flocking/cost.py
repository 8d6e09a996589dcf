"""The RHC flocking cost J(U) (6.6, 6.13, 6.18-6.21) and its analytic gradient.

J integrates F = potential + consensus + follow over the horizon with the double integrator,
plus soft bounds (6.6) and a barrier. Vectorized over a batch of plans (PSO particles) and
agents; pairwise terms run over a pruned candidate-pair list (pairs.py) so the cost is
near-linear in N. This numpy implementation is the reference; `kernels.py` compiles the same
arithmetic and the tests hold the two to each other.

Errata (README, where the chapter is wrong or silent):
- 6.17 is the control *vector*, not a cost; the potential cost is V = 1/2 sum_i sum_j psi_alpha
  = sum over pairs of psi_alpha(||r_i - r_j||_sigma) (6.13, 6.16).
- 6.18/6.20 use plain norms, which are not differentiable at 0 and bound the pull toward the
  leader. Each norm term is q_s(e) = s (sqrt(s^2 + |e|^2) - s) (pseudo-Huber: s|e| far away, the
  chapter's norm; |e|^2 / 2 near 0) or, with s = None, |e|^2 / 2. A squared per-agent pull
  squeezes the lattice onto the leader and a bounded one leaves the centroid metres behind
  (2-9 m in our first prototype), so an optional term N w |centroid - leader|^2 / 2 pulls the
  flock as a whole (the same force on every agent, no internal stress).
- 6.6's bounds become penalties: speed above speed_max, acceleration norm above accel_max
  (the box bounds per component are enforced by the optimizers).
- psi_alpha is bounded at contact: a barrier (safety/r - 1)^2 below the safety distance.
  Sampled once per period a pair could pass through another between two samples, so by
  default (`continuous_barrier`) the barrier acts on each pair's exact closest approach
  within each plan block (gcs/swarm/closest_approach.py), weighted by the block length; off,
  it acts on the samples as the other terms do.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gcs.swarm.closest_approach import closest_approach
from gcs.swarm.flocking import kernels
from gcs.swarm.flocking.pairs import PairIncidence
from gcs.swarm.flocking.potentials import PotentialParams, barrier, barrier_derivative
from gcs.swarm.flocking.ugv_prediction import HorizonModel
from gcs.swarm.flocking.weights import CostWeights, kernel_params, smooth_norm

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


KERNELS = ("numba", "numpy")


class HorizonCost:
    """J(U) for one planning instant: fixed initial states, leader prediction and pair list.

    Plans are accelerations U of shape (P, K, N, 2) (or (K, N, 2) for one plan). Internally
    positions and velocities at the S samples are stacked as X (P, 2S, N, 2) so each term is a
    handful of array operations, whatever P and N.
    """

    def __init__(
        self,
        potential: PotentialParams,
        weights: CostWeights,
        model: HorizonModel,
        pos0_ne_m: Array,
        vel0_ne_m_s: Array,
        leader_pos_ne_m: Array,
        leader_vel_ne_m_s: Array,
        pairs: IntArray | None = None,
        kernel: str = "numba",
    ) -> None:
        if kernel not in KERNELS:
            raise ValueError(f"HorizonCost kernel must be one of {KERNELS}, got {kernel!r}")
        self.kernel = kernel
        n = len(pos0_ne_m)
        s = len(model.t_s)
        if pos0_ne_m.shape != (n, 2) or vel0_ne_m_s.shape != (n, 2):
            raise ValueError(
                f"pos0_ne_m and vel0_ne_m_s must be (N, 2), got {pos0_ne_m.shape}, "
                f"{vel0_ne_m_s.shape}"
            )
        if leader_pos_ne_m.shape != (s, 2) or leader_vel_ne_m_s.shape != (s, 2):
            raise ValueError(
                f"leader states must be (S={s}, 2), got {leader_pos_ne_m.shape}, "
                f"{leader_vel_ne_m_s.shape}"
            )
        self.potential = potential
        self.weights = weights
        self.model = model
        self.n_agents = n
        self.n_samples = s
        pos0 = np.asarray(pos0_ne_m, dtype=float)
        vel0 = np.asarray(vel0_ne_m_s, dtype=float)
        # Free motion and the gains of the plan on the stacked state.
        t = model.t_s[:, None, None]
        self._free = np.concatenate([pos0 + vel0 * t, np.broadcast_to(vel0, (s, n, 2))])
        self._gain = np.concatenate([model.g_pos, model.g_vel])  # (2S, K)
        self._leader = np.concatenate([leader_pos_ne_m, leader_vel_ne_m_s])[:, None, :]
        ws = model.weights
        self._ws = ws[:, None]  # (S, 1) for pair arrays (P, S, E)
        self._follow_w = np.concatenate([weights.c1 * ws, weights.c2 * ws])[:, None, None]
        if pairs is None:
            i, j = np.triu_indices(n, k=1)
            pairs = np.stack([i, j], axis=-1)
        self.pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        self._incidence_cache: PairIncidence | None = None
        pi, pj = self.pairs[:, 0], self.pairs[:, 1]
        self._d0 = (pos0[pi] - pos0[pj], vel0[pi] - vel0[pj])  # pair states at t = 0
        self.evaluations = 0
        if kernel == "numba":
            self._fast = (
                np.ascontiguousarray(self._free),
                np.ascontiguousarray(self._gain),
                np.ascontiguousarray(self._leader[:, 0, :]),
                np.ascontiguousarray(ws, dtype=float),
                np.ascontiguousarray(self.pairs),
                np.ascontiguousarray(np.stack(self._d0)).reshape(2, -1, 2),
                kernel_params(potential, weights, model.dt_s),
                potential.hermite_table,
            )

    @property
    def _incidence(self) -> PairIncidence:
        """Pair -> agent scatter of the numpy path (built on first use)."""
        if self._incidence_cache is None:
            self._incidence_cache = PairIncidence(self.pairs, self.n_agents)
        return self._incidence_cache

    @property
    def shape(self) -> tuple[int, int, int]:
        """(K, N, 2): the shape of one plan."""
        return (self.model.steps, self.n_agents, 2)

    def states(self, acc: Array) -> tuple[Array, Array]:
        """Predicted positions and velocities (P, S, N, 2) under plans (P, K, N, 2)."""
        x = self._rollout(self._batch(acc))
        return x[:, : self.n_samples], x[:, self.n_samples :]

    def _batch(self, acc: Array) -> Array:
        acc = np.asarray(acc, dtype=float)
        if acc.shape == self.shape:
            return acc[None]
        if acc.ndim != 4 or acc.shape[1:] != self.shape:
            raise ValueError(f"plans must be {self.shape} or (P, *{self.shape}), got {acc.shape}")
        return acc

    def _rollout(self, acc: Array) -> Array:
        p, k, n, _ = acc.shape
        x = self._gain @ acc.reshape(p, k, n * 2)
        return x.reshape(p, -1, n, 2) + self._free

    def value(self, acc: Array) -> Array | float:
        """J for one plan (float) or a batch (P,)."""
        single = np.asarray(acc).shape == self.shape
        out = self._evaluate(self._batch(acc), grad=False)[0]
        return float(out[0]) if single else out

    def value_and_grad(self, acc: Array) -> tuple[Array | float, Array]:
        """J and dJ/dU, with the shapes of `value` and of the input."""
        single = np.asarray(acc).shape == self.shape
        val, grad = self._evaluate(self._batch(acc), grad=True)
        assert grad is not None
        if single:
            return float(val[0]), grad[0]
        return val, grad

    def _evaluate(self, acc: Array, grad: bool) -> tuple[Array, Array | None]:
        if self.kernel == "numba":
            self.evaluations += acc.shape[0]
            spp = self.model.samples_per_step
            total, g = kernels.evaluate(np.ascontiguousarray(acc), *self._fast, spp, grad)
            return total, (g if grad else None)
        return self._evaluate_numpy(acc, grad)

    def _evaluate_numpy(self, acc: Array, grad: bool) -> tuple[Array, Array | None]:
        """The reference implementation (the equations as array operations)."""
        self.evaluations += acc.shape[0]
        w = self.weights
        s = self.n_samples
        x = self._rollout(acc)  # (P, 2S, N, 2)
        p = x.shape[0]
        g_x = np.zeros_like(x)  # the reference always carries the gradient along

        # Follow the virtual leader (6.20): positions and velocities in one pass.
        e = x - self._leader
        if w.follow_position_scale_m is None and w.follow_velocity_scale_m_s is None:
            we = self._follow_w * e
            total = 0.5 * (we * e).sum(axis=(1, 2, 3))
            if grad:
                g_x += we
        else:
            total = np.zeros(p)
            for rows, c, scale in (
                (slice(0, s), w.c1, w.follow_position_scale_m),
                (slice(s, 2 * s), w.c2, w.follow_velocity_scale_m_s),
            ):
                q, dq = smooth_norm(e[:, rows], scale)
                wq = c * self._ws
                total += (wq * q).sum(axis=(1, 2))
                if grad:
                    g_x[:, rows] += wq[..., None] * dq

        # The group centroid follows the leader (a rigid pull: the same force on every agent).
        if w.follow_centroid_weight > 0.0:
            n = self.n_agents
            e_c = x[:, :s].sum(axis=2) * (1.0 / n) - self._leader[:s, 0]  # (P, S, 2)
            wc = w.follow_centroid_weight * self.model.weights[None, :, None]
            total += 0.5 * n * (wc * e_c * e_c).sum(axis=(1, 2))
            if grad:
                g_x[:, :s] += (wc * e_c)[:, :, None, :]

        # Speed bound (6.6) as a penalty.
        if w.speed_penalty_weight > 0.0:
            vel = x[:, s:]
            sq = vel[..., 0] ** 2 + vel[..., 1] ** 2
            if (sq > w.speed_max_m_s**2).any():
                speed = np.sqrt(sq)
                over = np.maximum(speed - w.speed_max_m_s, 0.0)
                total += w.speed_penalty_weight * (self._ws * over * over).sum(axis=(1, 2))
                if grad:
                    fac = 2.0 * w.speed_penalty_weight * self._ws * over / np.maximum(speed, 1e-12)
                    g_x[:, s:] += fac[..., None] * vel

        g_pair_acc = None
        if len(self.pairs):
            pair_total, g_pair_acc = self._pair_terms(x, acc, g_x if grad else None)
            total += pair_total

        k, n = self.model.steps, self.n_agents
        g_acc = (self._gain.T @ g_x.reshape(p, 2 * s, n * 2)).reshape(p, k, n, 2)
        if g_pair_acc is not None:
            g_acc += g_pair_acc

        # Control effort and the acceleration-norm bound, per block of dt.
        dt = self.model.dt_s
        if w.effort_weight > 0.0:
            total += 0.5 * w.effort_weight * dt * (acc * acc).sum(axis=(1, 2, 3))
            if grad:
                g_acc += w.effort_weight * dt * acc
        if w.accel_penalty_weight > 0.0:
            sq = acc[..., 0] ** 2 + acc[..., 1] ** 2
            if (sq > w.accel_max_m_s2**2).any():
                norm = np.sqrt(sq)
                over = np.maximum(norm - w.accel_max_m_s2, 0.0)
                total += w.accel_penalty_weight * dt * (over * over).sum(axis=(1, 2))
                if grad:
                    fac = 2.0 * w.accel_penalty_weight * dt * over / np.maximum(norm, 1e-12)
                    g_acc += fac[..., None] * acc
        return total, (g_acc if grad else None)

    def _pair_terms(self, x: Array, acc: Array, g_x: Array | None) -> tuple[Array, Array | None]:
        """Potential (6.13), barrier and consensus (6.18); adds their gradient into g_x and
        returns the part on the plan itself (the continuous barrier's) separately."""
        w = self.weights
        pot = self.potential
        s = self.n_samples
        ws = self._ws
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        d = x[:, :, i] - x[:, :, j]  # (P, 2S, E, 2)
        d_pos = d[:, :s]
        sq = d_pos[..., 0] ** 2 + d_pos[..., 1] ** 2
        root = np.sqrt(1.0 + pot.epsilon * sq)
        z = (root - 1.0) / pot.epsilon
        psi, ph, adj, dadj = pot.pair_profile(z)
        total = (ws * psi).sum(axis=(1, 2))
        grad = g_x is not None
        coef = ph / root  # d(term)/d(d_pos) = coef * d_pos
        barrier_on = w.barrier_weight > 0.0 and w.safety_distance_m > 0.0
        if barrier_on and not w.continuous_barrier:
            close = sq < w.safety_distance_m**2
            if close.any():
                dist = np.sqrt(sq)
                total += w.barrier_weight * (ws * barrier(dist, w.safety_distance_m)).sum(
                    axis=(1, 2)
                )
                if grad:
                    db = barrier_derivative(dist, w.safety_distance_m)
                    coef = coef + w.barrier_weight * db / np.maximum(dist, 1e-6)
        g_dvel = None
        if w.consensus_weight > 0.0:
            q, dq = smooth_norm(d[:, s:], w.consensus_scale_m_s)
            wa = w.consensus_weight * ws * adj
            total += (wa * q).sum(axis=(1, 2))
            if grad:
                coef = coef + w.consensus_weight * q * dadj / root
                g_dvel = wa[..., None] * dq
        g_d = None
        if grad:
            g_d = np.empty_like(d)
            g_d[:, :s] = (ws * coef)[..., None] * d_pos
            if g_dvel is None:
                g_d[:, s:] = 0.0
            else:
                g_d[:, s:] = g_dvel
        g_acc = None
        if barrier_on and w.continuous_barrier:
            b_total, g_acc = self._block_barrier(d, acc, g_d)
            total += b_total
        if g_x is not None and g_d is not None:
            g_x += self._incidence.scatter(g_d)
        return total, g_acc

    def _block_barrier(self, d: Array, acc: Array, g_d: Array | None) -> tuple[Array, Array | None]:
        """w_b dt barrier(closest approach) per pair and plan block; gradient into g_d (the
        block-start states) and returned on the plan (the block's relative acceleration)."""
        w = self.weights
        model = self.model
        s, spp, k = self.n_samples, model.samples_per_step, model.steps
        dt, safety = model.dt_s, w.safety_distance_m
        p, e = d.shape[0], len(self.pairs)
        starts = np.arange(1, k) * spp - 1  # sample rows at the starts of blocks 1..K-1
        r0 = np.empty((p, k, e, 2))
        v0 = np.empty((p, k, e, 2))
        r0[:, 0], v0[:, 0] = self._d0
        r0[:, 1:], v0[:, 1:] = d[:, starts], d[:, s + starts]
        a_rel = acc[:, :, self.pairs[:, 0]] - acc[:, :, self.pairs[:, 1]]

        def norm(u: Array) -> Array:
            return np.sqrt(u[..., 0] ** 2 + u[..., 1] ** 2)

        # |r(t)| >= |r0| - |v0| t - |a| t^2 / 2: most pairs cannot reach the barrier at all.
        near = norm(r0) - norm(v0) * dt - 0.5 * dt * dt * norm(a_rel) < safety
        total = np.zeros(p)
        if not near.any():
            return total, None
        idx = np.nonzero(near)
        r, v, a = r0[idx], v0[idx], a_rel[idx]
        msq, t = closest_approach(r, v, a, dt)
        dist = np.sqrt(msq)
        total += np.bincount(
            idx[0], weights=w.barrier_weight * dt * barrier(dist, safety), minlength=p
        )
        if g_d is None:
            return total, None
        # d barrier / d msq, then the envelope theorem through the minimizer t*.
        dbdm = (
            w.barrier_weight
            * dt
            * barrier_derivative(dist, safety)
            / (2.0 * np.maximum(dist, 1e-6))
        )
        pstar = r + v * t[:, None] + 0.5 * a * (t * t)[:, None]
        g_r = (2.0 * dbdm)[:, None] * pstar
        g_pos, g_vel, g_acc = np.zeros((3, p, k, e, 2))
        g_pos[idx] = g_r
        g_vel[idx] = g_r * t[:, None]
        g_acc[idx] = 0.5 * g_r * (t * t)[:, None]
        g_d[:, starts] += g_pos[:, 1:]
        g_d[:, s + starts] += g_vel[:, 1:]
        return total, self._incidence.scatter(g_acc)

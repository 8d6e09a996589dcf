"""Receding-horizon flocking of the UGVs (6.6): one centralized plan per control period.

Optimizers (`flocking.optimizer`):
- "pso": the chapter's method exactly (inertia-weight PSO, 20 particles, 80 iterations,
  uniform initial swarm in the acceleration box), kept as the literal baseline.
- "gradient": projected L-BFGS (box bounds) on the analytic gradient, warm-started from the
  previous plan shifted by one period.
- "memetic": a PSO that converges: the swarm is seeded with the shifted previous plan and the
  gradient solution (plus particles scattered around it) and the final gbest is polished by
  gradient steps. By construction it never ends worse than "gradient".
The plan is K = T_p / delta piecewise-constant accelerations per UGV; the first t_c of it is
executed before the next plan replaces it (the rest serves the delay buffers, 6.2.5.2).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking import kernels
from gcs.swarm.flocking.cost import HorizonCost
from gcs.swarm.flocking.pairs import candidate_pairs
from gcs.swarm.flocking.potentials import PotentialParams
from gcs.swarm.flocking.ugv_prediction import HorizonModel
from gcs.swarm.flocking.weights import CostWeights
from gcs.swarm.optim.projected_lbfgs import minimize_box
from gcs.swarm.optim.projected_lbfgs import warm_up as lbfgs_warm_up
from gcs.swarm.optim.pso import pso_minimize

Array = NDArray[np.float64]
LeaderPrediction = Callable[[Array], tuple[Array, Array]]
"""Leader (position, velocity), each (T, 2), at times (T,) relative to the planning instant."""

OPTIMIZERS = ("pso", "gradient", "memetic")


@dataclass(frozen=True)
class PlanResult:
    """An optimized horizon: accelerations (K, N, 2), its cost and the evaluations spent."""

    acc_ne_m_s2: Array
    cost: float
    evaluations: int
    optimizer: str


class RhcPlanner:
    """Builds the horizon cost for the current states and minimizes it."""

    def __init__(
        self,
        cfg: FlockingConfig,
        accel_max_m_s2: float,
        speed_max_m_s: float,
        seed: int,
        optimizer: str | None = None,
    ) -> None:
        self.cfg = cfg
        self.optimizer = optimizer or cfg.optimizer
        if self.optimizer not in OPTIMIZERS:
            raise ValueError(f"RhcPlanner optimizer must be one of {OPTIMIZERS}, got {optimizer!r}")
        self.accel_max_m_s2 = accel_max_m_s2
        self.model = HorizonModel.build(cfg.period_s, cfg.horizon_steps, cfg.samples_per_step)
        self.potential = PotentialParams.from_config(cfg)
        self.weights = CostWeights.from_config(cfg, accel_max_m_s2, speed_max_m_s)
        self.rng = np.random.default_rng(seed)
        if cfg.cost_kernel == "numba":
            kernels.warm_up()  # compile (or load the cache) now, not on mission time
        lbfgs_warm_up()

    def build_cost(
        self, pos_ne_m: Array, vel_ne_m_s: Array, leader: LeaderPrediction
    ) -> HorizonCost:
        """The horizon cost at the current states, with pruned pairs."""
        lp, lv = leader(self.model.t_s)
        pairs = candidate_pairs(
            pos_ne_m, vel_ne_m_s, self.cfg.range_m, self.cfg.pair_margin_m, self.cfg.horizon_s
        )
        return HorizonCost(
            self.potential,
            self.weights,
            self.model,
            pos_ne_m,
            vel_ne_m_s,
            lp,
            lv,
            pairs,
            kernel=self.cfg.cost_kernel,
        )

    def plan(
        self,
        pos_ne_m: Array,
        vel_ne_m_s: Array,
        leader: LeaderPrediction,
        warm_start: Array | None = None,
    ) -> PlanResult:
        """Minimize J from the states; `warm_start` (K, N, 2) is e.g. the shifted last plan."""
        cost = self.build_cost(pos_ne_m, vel_ne_m_s, leader)
        shape = cost.shape
        x0 = np.zeros(shape) if warm_start is None else np.asarray(warm_start, dtype=float)
        if x0.shape != shape:
            raise ValueError(f"warm_start must be {shape}, got {x0.shape}")
        x0 = np.clip(x0, -self.accel_max_m_s2, self.accel_max_m_s2)
        budget = self.cfg.evaluation_budget
        if self.optimizer == "pso":
            acc, val = self._pso(cost, budget)
        elif self.optimizer == "gradient":
            fev = None if budget is None else self._gradient_fev(budget)
            acc, val = self._gradient(cost, x0, self.cfg.gradient.max_iterations, fev)
        else:
            acc, val = self._memetic(cost, x0, budget)
        return PlanResult(acc.reshape(shape), float(val), cost.evaluations, self.optimizer)

    def _bounds(self, cost: HorizonCost) -> tuple[Array, Array]:
        dim = int(np.prod(cost.shape))
        a = self.accel_max_m_s2
        return np.full(dim, -a), np.full(dim, a)

    def _gradient_fev(self, budget: float) -> int:
        """Value-and-gradient evaluations a budget of value evaluations buys (at least 2)."""
        return max(2, int(budget / self.cfg.gradient_evaluation_cost))

    @staticmethod
    def _pso_iterations(budget: float, particles: int) -> int:
        """PSO iterations a budget buys: the initial swarm, then one swarm per iteration."""
        return max(0, int(budget // particles) - 1)

    def _pso(self, cost: HorizonCost, budget: int | None = None) -> tuple[Array, float]:
        lo, hi = self._bounds(cost)
        shape = cost.shape
        iterations = None
        if budget is not None:
            iterations = self._pso_iterations(budget, self.cfg.pso.particles)
        res = pso_minimize(
            lambda x: cost.value(x.reshape(-1, *shape)),
            lo,
            hi,
            self.cfg.pso,
            self.rng,
            iterations=iterations,
        )
        return res.x, res.value

    def _gradient(
        self, cost: HorizonCost, x0: Array, max_iter: int, max_fev: int | None = None
    ) -> tuple[Array, float]:
        shape = cost.shape
        lo, hi = self._bounds(cost)

        def fun(x: Array) -> tuple[float, Array]:
            f, g = cost.value_and_grad(x.reshape(shape))
            return float(f), g.ravel()

        res = minimize_box(
            fun,
            x0.ravel(),
            lo,
            hi,
            max_iter=max_iter if max_fev is None else max(max_iter, max_fev),
            ftol=self.cfg.gradient.tolerance,
            max_fev=max_fev,
        )
        return res.x, res.fun

    def _memetic(
        self, cost: HorizonCost, x0: Array, budget: int | None = None
    ) -> tuple[Array, float]:
        """Gradient solution, a PSO seeded around it, the best polished. Under a budget the
        three stages get 40 %, 40 % and 20 % of it."""
        mcfg = self.cfg.memetic
        shape = cost.shape
        lo, hi = self._bounds(cost)
        grad_fev = pso_iter = polish_fev = None
        if budget is not None:
            grad_fev = self._gradient_fev(0.4 * budget)
            pso_iter = self._pso_iterations(0.4 * budget, mcfg.particles)
            polish_fev = self._gradient_fev(0.2 * budget)
        x_grad, f_grad = self._gradient(cost, x0, self.cfg.gradient.max_iterations, grad_fev)
        spread = mcfg.spread * self.accel_max_m_s2
        scatter = x_grad + self.rng.normal(0.0, spread, size=(mcfg.particles - 2, x_grad.size))
        seeds = np.vstack([x0.ravel(), x_grad, scatter])
        res = pso_minimize(
            lambda x: cost.value(x.reshape(-1, *shape)),
            lo,
            hi,
            self.cfg.pso,
            self.rng,
            init=seeds,
            particles=mcfg.particles,
            iterations=mcfg.iterations if pso_iter is None else pso_iter,
        )
        best, f_best = (res.x, res.value) if res.value < f_grad else (x_grad, f_grad)
        if mcfg.polish_iterations > 0 or polish_fev is not None:
            polished, f_pol = self._gradient(cost, best, mcfg.polish_iterations, polish_fev)
            if f_pol <= f_best:
                best, f_best = polished, f_pol
        return best, f_best


def shift_plan(acc: Array, blocks: int) -> Array:
    """A plan (K, N, 2) advanced by `blocks` periods, the last element repeated (warm start)."""
    k = acc.shape[0]
    blocks = int(np.clip(blocks, 0, k))
    if blocks == 0:
        return acc.copy()
    tail = np.repeat(acc[-1:], blocks, axis=0)
    return np.concatenate([acc[blocks:], tail], axis=0)[:k]

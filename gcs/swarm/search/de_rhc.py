"""DE-based receding-horizon search (6.41-6.49): every UAV's next p track points at once.

Each decision is one DE run over the joint vector of every UAV's p heading changes (N * p
variables in [-1, 1], see objective.py), maximizing J. The population is seeded with the
previous plan shifted by one step (what the UAV would fly if nothing changed: feasible by the
previous decision's terminal loiter circle, so recursive feasibility holds), straight ahead and
both hard turns. DE's greedy selection is elitist, so the result is never worse than the shifted
previous plan. If the best plan still violates a constraint (no feasible candidate in the
population), each UAV falls back to the safest member of a small manoeuvre library. The same
planner serves de-rhc (no guidance: only the previous plan and the fixed seeds) and de-guided
(the guidance's seed and terminal values); search.optimizer = "none" replaces the DE by the
best of the seeds and the library.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from gcs.config.search import DeConfig
from gcs.swarm.optim.de_blocks import minimize_de_blocks
from gcs.swarm.search.objective import (
    Evaluation,
    SearchProblem,
    UnionScratch,
    evaluate,
    penalized_per_uav,
    violations_and_points,
)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PlanResult:
    """Chosen heading changes u (N, p) in [-1, 1] and their evaluation."""

    u: Array
    evaluation: Evaluation
    nfev: int


@lru_cache(maxsize=8)
def _library(horizon: int) -> Array:
    levels = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
    seqs = []
    split = max(1, horizon // 2)
    for a in levels:
        for b in levels:
            seq = np.full(horizon, b)
            seq[:split] = a
            seqs.append(seq)
    out = np.unique(np.asarray(seqs), axis=0)
    out.setflags(write=False)
    return out


def manoeuvre_library(horizon: int) -> Array:
    """(m, p) turn sequences: constant turns, and a turn followed by a different turn.

    Built once per horizon (read-only: callers copy what they change).
    """
    return _library(horizon)


def track_candidates(seed: Array, horizon: int) -> Array:
    """Turn sequences around a seed: offsets on a leading run of steps, plus the library."""
    offsets = np.concatenate([np.linspace(-1.0, 1.0, 9), [-0.1, -0.05, 0.05, 0.1]])
    out = [seed[None, :]]
    for k in range(1, horizon + 1):
        cand = np.repeat(seed[None, :], len(offsets), axis=0)
        cand[:, :k] += offsets[:, None]
        out.append(cand)
    out.append(manoeuvre_library(horizon))
    return np.clip(np.concatenate(out), -1.0, 1.0)


def repair(problem: SearchProblem, u: Array, clear: NDArray[np.bool_] | None = None) -> Array:
    """Per UAV, keep a feasible row of u; else the feasible candidate around it closest to it.

    clear: per UAV, whether its row is already known to be feasible (saves the batched check).
    Feasibility is the objective's own violation count, so repair and the DE agree on it.
    """
    out = u.copy()
    # one batched check first: in the common case every row is already feasible
    if clear is None:
        clear = evaluate(problem, u.reshape(1, -1)).violations_uav[0] == 0
    for i in range(problem.n_uav):
        if clear[i]:
            continue
        sub = single_uav(problem, i)
        cand = np.concatenate([u[i][None, :], track_candidates(u[i], problem.horizon)])
        viol, pts = violations_and_points(sub, cand)
        if viol[0] == 0:
            continue
        pts = pts[:, 0]
        err = np.sum((pts[1:] - pts[0][None]) ** 2, axis=(1, 2))
        out[i] = cand[1 + int(np.lexsort((err, viol[1:]))[0])]
    return out


def shift_plan(u_prev: Array) -> Array:
    """The previous plan after its first step was flown: drop it, then keep turning as before.

    Repeating the last step's turn continues the terminal loiter circle when the last step was
    a hard turn, and straight flight otherwise.
    """
    if u_prev.shape[1] == 1:
        return u_prev.copy()
    return np.concatenate([u_prev[:, 1:], u_prev[:, -1:]], axis=1)


def safe_fallback(problem: SearchProblem, u: Array) -> Array:
    """Per UAV, replace a violating plan by the library plan with fewest violations (then
    closest to the wanted plan)."""
    lib = manoeuvre_library(problem.horizon)
    out = u.copy()
    for i in range(problem.n_uav):
        sub = single_uav(problem, i)
        viol = evaluate(sub, np.concatenate([u[i][None, :], lib])).violations
        if viol[0] == 0:
            continue
        dist = np.sum((lib - u[i]) ** 2, axis=1)
        out[i] = lib[np.lexsort((dist, viol[1:]))[0]]
    return out


def single_uav(problem: SearchProblem, i: int) -> SearchProblem:
    """The problem restricted to UAV i (for per-UAV checks)."""
    return replace(
        problem,
        pos_ne_m=problem.pos_ne_m[i : i + 1],
        heading_rad=problem.heading_rad[i : i + 1],
        speed_m_s=problem.speed_m_s[i : i + 1],
        step_m=problem.step_m[i : i + 1],
        terminal=problem.terminal[i : i + 1],
        ref_ne_m=None if problem.ref_ne_m is None else problem.ref_ne_m[i : i + 1],
        ref_weight=None if problem.ref_weight is None else problem.ref_weight[i : i + 1],
    )


class DeRhcPlanner:
    """The chapter's planner: DE over all UAVs' next p track points, maximizing J.

    The DE is minimize_de_blocks: one population of joint vectors, selection per UAV block
    (J is a sum of per-UAV terms plus weak pair terms), so N cooperating 5-variable DEs share
    each batched evaluation; in 20 variables a joint-selection DE needs many times the budget.
    optimizer = "none" skips the DE (search.optimizer): each UAV takes the best, by J in the
    context of the others, of its seed rows and the manoeuvre library.
    """

    def __init__(
        self, cfg: DeConfig, rng: np.random.Generator, optimizer: Literal["de", "none"] = "de"
    ) -> None:
        self.cfg = cfg
        self.rng = rng
        self.optimizer = optimizer
        self._scratch = UnionScratch()

    def _seed_rows(
        self, problem: SearchProblem, u_prev: Array | None, guide: Array | None
    ) -> list[Array]:
        """The guide and the shifted previous plan, each made feasible per UAV (if given)."""
        n, p = problem.n_uav, problem.horizon
        good: list[Array] = []
        g_row = guide if guide is not None and guide.shape == (n, p) else None
        w_row = shift_plan(u_prev) if u_prev is not None and u_prev.shape == (n, p) else None
        rows = [r for r in (g_row, w_row) if r is not None]
        if rows:  # both seeds' feasibility in one batch
            ok = evaluate(problem, np.stack([r.reshape(-1) for r in rows]), self._scratch)
            clear = ok.violations_uav == 0
        if g_row is not None:
            good.append(repair(problem, g_row, clear[0]))
        if w_row is not None:
            warm = repair(problem, w_row, clear[-1])
            if g_row is not None:
                has = np.any(g_row != 0.0, axis=1, keepdims=True)
                good.append(np.where(has, good[0], warm))
            good.append(warm)
        return good

    def _swap_rows(
        self, problem: SearchProblem, u: Array, options: list[Array]
    ) -> tuple[Array, Evaluation, int]:
        """Per UAV, its row of u swapped for the best of the options' rows where that raises J.

        One batch: each UAV's row swapped for each option's row, scored per UAV in the context
        of the others, and u itself last; the swaps are kept together only if J rose.
        """
        n, m = problem.n_uav, len(options)
        trial = np.repeat(u[None], n * m + 1, axis=0)
        for i in range(n):
            for k, g in enumerate(options):
                trial[i * m + k, i] = g[i]
        ev_trial = evaluate(problem, trial.reshape(len(trial), -1), self._scratch)
        f = ev_trial.penalized_cost_uav()
        f_now = f[-1]
        nfev = len(trial)
        pick = u.copy()
        for i in range(n):
            f_rows = f[i * m : (i + 1) * m, i]
            k = int(np.argmin(f_rows))
            if f_rows[k] < f_now[i]:
                pick[i] = options[k][i]
        ev = ev_trial.row(len(trial) - 1)  # u, scored in the same batch
        if not np.array_equal(pick, u):
            ev_pick = evaluate(problem, pick.reshape(1, -1), self._scratch)
            nfev += 1
            if ev_pick.penalized_cost()[0] < ev.penalized_cost()[0]:
                return pick, ev_pick, nfev
        return u, ev, nfev

    def plan(
        self, problem: SearchProblem, u_prev: Array | None = None, guide: Array | None = None
    ) -> PlanResult:
        """One decision.

        u_prev: the previous decision's (N, p) plan for these UAVs, if any. guide: an (N, p)
        seed from the guidance (e.g. the turns that follow the sweep route). Both are made
        feasible per UAV before seeding: the population is joint, and one UAV's infeasible
        seed row would otherwise disqualify every other UAV's good row with it. After DE each
        UAV's row is swapped for its seed rows where that raises J (J is nearly separable across
        UAVs, so this coordinate-wise polish is cheap and never makes the plan worse).
        """
        n, p = problem.n_uav, problem.horizon
        good = self._seed_rows(problem, u_prev, guide)
        ev: Evaluation | None = None
        if self.optimizer == "none":
            lib = [np.tile(row, (n, 1)) for row in manoeuvre_library(p)]
            base = good[0] if good else np.zeros((n, p))
            u, ev, nfev = self._swap_rows(problem, base, good[1:] + lib)
        else:
            u, nfev = self._de(problem, good)
            if good:
                u, ev, extra = self._swap_rows(problem, u, good)
                nfev += extra
        if ev is None:
            ev = evaluate(problem, u.reshape(1, -1), self._scratch)
        if ev.violations[0] > 0:
            u = safe_fallback(problem, u)
            ev = evaluate(problem, u.reshape(1, -1), self._scratch)
        return PlanResult(u=u, evaluation=ev, nfev=nfev)

    def _de(self, problem: SearchProblem, good: list[Array]) -> tuple[Array, int]:
        """The block DE, seeded with the good rows, straight ahead and both hard turns."""
        n, p = problem.n_uav, problem.horizon
        seeds = [*good, np.zeros((n, p)), np.full((n, p), 1.0), np.full((n, p), -1.0)]
        init = np.stack([s_.reshape(-1) for s_ in seeds])
        res = minimize_de_blocks(
            penalized_per_uav(problem, self._scratch),
            -np.ones(n * p),
            np.ones(n * p),
            n,
            self.rng,
            population=self.cfg.population,
            generations=self.cfg.generations,
            f=self.cfg.f,
            f_dither=self.cfg.f_dither,
            cr=self.cfg.cr,
            strategy=self.cfg.strategy,
            init=init,
        )
        return res.x.reshape(n, p), res.nfev

"""Baseline search planners on the same map, constraints and UAV model as DE-RHC.

- lawnmower: parallel north-south sweeps one footprint apart over one strip per UAV
  (sweep.py: whole lanes, Dubins turns at R_min). The UAV follows its route with a small
  turn-limited tracker that never enters a forbidden zone: where a lane crosses one it flies
  around. The map is ignored. When a route is done it is flown again in reverse.
- greedy: the chapter's "local optimal strategy": each UAV in turn takes the best single next
  step (9 headings) for the same cell values, union and hormone, with no look-ahead.
- random: the chapter's "random strategy": a random feasible heading change each step.
Every planner returns heading changes u in [-1, 1] per step, like DE-RHC.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from gcs.config.world import AreaConfig
from gcs.swarm.search.de_rhc import PlanResult, single_uav, track_candidates
from gcs.swarm.search.objective import (
    SearchProblem,
    UnionScratch,
    candidate_tracks,
    evaluate,
    violations,
)
from gcs.swarm.search.sweep import Route, join_route, strip_route, tracking_seed

Array = NDArray[np.float64]


def _one_step(problem: SearchProblem) -> SearchProblem:
    return replace(problem, horizon=1)


class GreedyPlanner:
    """Best single next step per UAV (in id order), no look-ahead, no value-to-go."""

    def __init__(self, n_options: int = 9) -> None:
        self.options = np.linspace(-1.0, 1.0, n_options)
        self._scratch = UnionScratch()

    def plan(self, problem: SearchProblem, u_prev: Array | None = None) -> PlanResult:
        """One step per UAV; cells an earlier UAV will see are worth nothing to later ones."""
        base = _one_step(problem)
        value = problem.cell_value.copy()
        u = np.zeros((problem.n_uav, 1))
        for i in range(problem.n_uav):
            sub = replace(
                single_uav(base, i),
                cell_value=value,
                terminal=np.zeros((1, problem.area.n_cells)),
            )
            ev = evaluate(sub, self.options[:, None], self._scratch)
            score = np.where(ev.violations > 0, -np.inf, ev.j)
            if np.all(~np.isfinite(score)):
                k = int(np.argmin(ev.violations))
            else:
                k = int(np.argmax(score))
            u[i, 0] = self.options[k]
            tr = candidate_tracks(sub, u[i][None, :])
            cells, valid = problem.swath.path_cells(tr.samples_ne_m, problem.area)
            value[cells[valid]] = 0.0
        ev = evaluate(base, u.reshape(1, -1), self._scratch)
        return PlanResult(u=u, evaluation=ev, nfev=problem.n_uav * len(self.options))


class RandomPlanner:
    """A uniformly random heading change per UAV and step, redrawn until it is feasible."""

    def __init__(self, rng: np.random.Generator, tries: int = 32) -> None:
        self.rng = rng
        self.tries = tries

    def plan(self, problem: SearchProblem, u_prev: Array | None = None) -> PlanResult:
        """One random feasible step per UAV.

        The draws always include both hard turns: the UAV came in on a plan whose loiter
        circle was clear, and a hard turn keeps it on that circle, so a feasible step exists.
        """
        base = _one_step(problem)
        u = np.zeros((problem.n_uav, 1))
        for i in range(problem.n_uav):
            sub = single_uav(base, i)
            draws = self.rng.uniform(-1.0, 1.0, (self.tries, 1))
            cand = np.concatenate([draws, [[1.0], [-1.0]]])
            v = violations(sub, candidate_tracks(sub, cand))
            u[i, 0] = cand[int(np.argmin(v)), 0]
        ev = evaluate(base, u.reshape(1, -1))
        return PlanResult(u=u, evaluation=ev, nfev=problem.n_uav * self.tries)


def track_reference(problem: SearchProblem, refs: Array, seed: Array) -> Array:
    """The seed if it is feasible, else the feasible candidate (p,) closest to the references.

    problem must be a single-UAV problem. If every candidate violates a constraint (never seen),
    the one with the fewest violations wins.
    """
    if violations(problem, candidate_tracks(problem, seed[None, :]))[0] == 0:
        return seed
    cand = track_candidates(seed, problem.horizon)
    tr = candidate_tracks(problem, cand)
    step = float(problem.step_m[0])
    err = np.sum((tr.points_ne_m[:, 0] - refs[None]) ** 2, axis=(1, 2)) / step**2
    viol = violations(problem, tr)
    return cand[int(np.lexsort((err, viol))[0])]


class LawnmowerPlanner:
    """Parallel sweeps of each UAV's strip, flown by a turn-limited, zone-avoiding tracker.

    The map is ignored. When a UAV's route is done it flies it again in reverse.
    """

    def __init__(self, area: AreaConfig, strips: list[tuple[float, float]], swath_m: float) -> None:
        self.area = area
        self.strips = strips
        self.swath_m = swath_m
        self.routes: list[Route] = []
        self.progress_m: list[float] = []

    def _pose(self, problem: SearchProblem, i: int) -> tuple[float, float, float]:
        return (
            float(problem.pos_ne_m[i, 0]),
            float(problem.pos_ne_m[i, 1]),
            float(problem.heading_rad[i]),
        )

    def plan(self, problem: SearchProblem, u_prev: Array | None = None) -> PlanResult:
        """Track each UAV's route for the next p steps without entering a forbidden zone."""
        if not self.routes:
            for i in range(problem.n_uav):
                pose = self._pose(problem, i)
                route = strip_route(
                    self.area, self.strips[i], pose, self.swath_m, problem.turn_radius_m
                )
                self.routes.append(route)
                self.progress_m.append(0.0)
        p = problem.horizon
        u = np.zeros((problem.n_uav, p))
        for i in range(problem.n_uav):
            step = float(problem.step_m[i])
            route = self.routes[i]
            s0 = route.project(
                problem.pos_ne_m[i], self.progress_m[i] - step, self.progress_m[i] + 3 * step
            )
            if s0 >= route.length_m - step:
                route = join_route(self._pose(problem, i), route.reversed(), problem.turn_radius_m)
                self.routes[i] = route
                s0 = 0.0
            self.progress_m[i] = s0
            sub = single_uav(problem, i)
            refs, seed = tracking_seed(
                route,
                s0,
                problem.pos_ne_m[i],
                float(problem.heading_rad[i]),
                step,
                p,
                float(sub.dpsi_max_rad[0]),
            )
            u[i] = track_reference(sub, refs, seed)
        ev = evaluate(problem, u.reshape(1, -1))
        return PlanResult(u=u, evaluation=ev, nfev=problem.n_uav * 80)

"""The receding-horizon search objective J (6.41-6.49), batched over candidate plans.

A candidate is, per UAV, p heading changes u in [-1, 1] scaled by dpsi_max = L / R_min (so every
candidate respects the minimum turning radius, see geometry.py). For a batch of B candidates
J has shape (B,):

    J = sum over the union of all footprints of cell_value            (JT, JF, coverage)
        + w3 (JC1 + alpha_C JC2) - w4 C + terminal value at each plan's end

cell_value is built by the controller: w1 p (or w1 Pd p, search.target_reward) + w2 (1 - chi) p,
plus the coverage reward when search.coverage_reward is on; the terminal value and the sweep
reference come from the guidance (search.guidance), zero for the chapter's planner (de-rhc).

Errata fixed here (each named where it is computed):
- 6.43/6.44 sum p over each UAV's footprints, so overlapping tracks of different UAVs score
  higher than disjoint ones. We score the union of every footprint of every UAV of the
  candidate: a cell counts once (ObjectiveWeights.footprint_union; search.footprint =
  "per_uav" sums each UAV's own union instead, as printed).
- 6.45 telescopes to H(x_k) - H(x_{k+p}). We sum H(x_k) - H(x_{k+n}) over n = 1..p, so the whole
  track is scored, not its end.
- 6.47 f_o = exp(r0 d cos(theta/2)) grows with distance and includes i = j. We penalize close,
  same-heading pairs of distinct UAVs: f_o = exp(-r0 d / D) (1 + cos theta) / 2, D the footprint
  diameter; JC2 = -sum over i < j and n of f_o.
- 6.49 is constant at fixed speed (every candidate flies p steps of length L at v). We keep it
  and add turn_cost_s_per_rad * |dpsi| so needless weaving costs something.
Sweep reference (our addition, guidance.py): a sweeping UAV is pulled toward its strip's
route, w_track * -(squared distance to the reference points in steps).
Constraints: a sample inside a (margin-grown) forbidden zone or outside the flight box, or a
final pose whose two minimum-radius loiter circles are both blocked, counts as a violation;
the optimizers treat any violation as infeasible (lexicographic penalty).

Two implementations: the compiled kernel (objective_compiled.py, the default) and the numpy
reference (objective_numpy.py) it is tested against; SearchProblem.backend picks one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from gcs.swarm.search.geometry import ArcTrack, arc_track, escape_circles
from gcs.swarm.search.objective_compiled import (
    evaluate_compiled,
    penalized_uav_compiled,
    violations_and_points_compiled,
)
from gcs.swarm.search.objective_numpy import evaluate_numpy, union_sum
from gcs.swarm.search.problem import (
    VIOLATION_PENALTY,
    Evaluation,
    ObjectiveWeights,
    SearchProblem,
    UnionScratch,
)

__all__ = [
    "VIOLATION_PENALTY",
    "Evaluation",
    "ObjectiveWeights",
    "SearchProblem",
    "UnionScratch",
    "candidate_tracks",
    "evaluate",
    "penalized",
    "penalized_per_uav",
    "union_sum",
    "violations",
    "violations_and_points",
]

Array = NDArray[np.float64]


def candidate_tracks(problem: SearchProblem, u: Array) -> ArcTrack:
    """Arc tracks for a batch of candidates u (B, N*p) in [-1, 1]."""
    n, p = problem.n_uav, problem.horizon
    b = u.shape[0]
    dpsi = u.reshape(b, n, p) * problem.dpsi_max_rad[None, :, None]
    return arc_track(
        np.broadcast_to(problem.pos_ne_m, (b, n, 2)),
        np.broadcast_to(problem.heading_rad, (b, n)),
        dpsi,
        np.broadcast_to(problem.step_m, (b, n)),
        problem.samples_per_step,
    )


def violations(problem: SearchProblem, tracks: ArcTrack) -> Array:
    """(B,) number of forbidden samples plus one per UAV without a clear loiter circle."""
    end_pos = tracks.points_ne_m[:, :, -1, :]
    end_psi = tracks.headings_rad[:, :, -1]
    circles = escape_circles(end_pos, end_psi, problem.turn_radius_m)
    m = tracks.samples_ne_m.shape[2]
    blocked = problem.raster.lookup(np.concatenate([tracks.samples_ne_m, circles], axis=2))
    count = blocked[:, :, :m].sum(axis=(1, 2)).astype(float)
    half = circles.shape[2] // 2
    trapped = blocked[:, :, m : m + half].any(axis=-1) & blocked[:, :, m + half :].any(axis=-1)
    return count + trapped.sum(axis=1)


def evaluate(problem: SearchProblem, u: Array, scratch: UnionScratch | None = None) -> Evaluation:
    """J and violations for candidates u (B, N*p) (the hot path of every planner)."""
    if problem.backend == "numpy":
        return evaluate_numpy(problem, u, scratch)
    return evaluate_compiled(problem, u, scratch)


def violations_and_points(problem: SearchProblem, u: Array) -> tuple[Array, Array]:
    """Violations (B,) and track points (B, N, p, 2) of candidates u (B, N*p)."""
    if problem.backend == "numpy":
        return evaluate_numpy(problem, u).violations, candidate_tracks(problem, u).points_ne_m
    return violations_and_points_compiled(problem, u)


def penalized_per_uav(
    problem: SearchProblem, scratch: UnionScratch | None = None
) -> Callable[[Array], Array]:
    """The block-DE objective: u (B, N*p) -> per-UAV -J + penalty * violations, (B, N)."""
    table = scratch or UnionScratch()
    if problem.backend == "compiled":

        def fast(u: Array) -> Array:
            return penalized_uav_compiled(problem, u, table)

        return fast

    def fn(u: Array) -> Array:
        return evaluate(problem, u, table).penalized_cost_uav()

    return fn


def penalized(
    problem: SearchProblem, scratch: UnionScratch | None = None
) -> Callable[[Array], Array]:
    """The DE objective: u (B, N*p) -> -J + penalty * violations."""
    table = scratch or UnionScratch()

    def fn(u: Array) -> Array:
        return evaluate(problem, u, table).penalized_cost()

    return fn

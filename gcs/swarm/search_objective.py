"""The receding-horizon search objective J (6.41-6.49), batched over candidate plans.

A candidate is, per UAV, p heading changes u in [-1, 1] scaled by dpsi_max = L / R_min (so every
candidate respects the minimum turning radius, see search_geometry). For a batch of B
candidates J has shape (B,):

    J = sum over the union of all footprints of cell_value            (JT, JF, coverage)
        + w3 (JC1 + alpha_C JC2) - w4 C + terminal value at each plan's end

Errata fixed here (DESIGN.md section 6, each named where it is computed):
- 6.43/6.44 sum p over each UAV's footprints, counting a cell once per look and per UAV, so
  overlapping tracks score higher than disjoint ones. We score the union of every footprint
  of every UAV of the candidate: a cell counts once.
- 6.45 telescopes to H(x_k) - H(x_{k+p}). We sum H(x_k) - H(x_{k+n}) over n = 1..p, so the whole
  track is scored, not its end.
- 6.47 f_o = exp(r0 d cos(theta/2)) grows with distance and includes i = j. We penalize close,
  same-heading pairs of distinct UAVs: f_o = exp(-r0 d / D) (1 + cos theta) / 2, D the footprint
  diameter; JC2 = -sum over i < j and n of f_o.
- 6.49 is constant at fixed speed (every candidate flies p steps of length L at v). We keep it
  and add turn_cost_s_per_rad * |dpsi| so needless weaving costs something.
Coverage completion (our addition, search_sweep): a UAV with nothing better to do is pulled
toward its strip's sweep route, w_track * -(squared distance to the reference points in steps).
Constraints: a sample inside a (margin-grown) forbidden zone or outside the flight box, or a
final pose whose two minimum-radius loiter circles are both blocked, counts as a violation;
the optimizers treat any violation as infeasible (lexicographic penalty).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.world import AreaConfig
from gcs.swarm.search_geometry import (
    ArcTrack,
    ForbiddenRaster,
    PaddedGrid,
    SwathStencil,
    arc_track,
    escape_circles,
    swath_entries,
    vertex_index,
)

Array = NDArray[np.float64]

VIOLATION_PENALTY = 1.0e6


@dataclass(frozen=True)
class ObjectiveWeights:
    """The scalar weights of J (see SearchConfig for meanings and defaults)."""

    w3: float
    w4: float
    alpha_c: float
    r0: float
    turn_cost_s_per_rad: float
    footprint_diameter_m: float
    w_track: float = 0.0


@dataclass(frozen=True)
class SearchProblem:
    """Everything one decision needs; built by the controller from the map, no ground truth.

    cell_value: (n_cells,) reward for a cell entering the union of footprints.
    hormone: (n_cells,) the H layer. terminal: (N, n_cells) value of ending a plan in a cell.
    Poses: (N, 2) positions, (N,) headings/speeds; step_m (N,) track-point spacing.
    ref_ne_m (N, p, 2) and ref_weight (N,): sweep reference points per UAV (coverage completion,
    see search_sweep); a UAV with weight 0 has none.
    """

    area: AreaConfig
    cell_value: Array
    hormone: Array
    terminal: Array
    raster: ForbiddenRaster
    swath: SwathStencil
    pos_ne_m: Array
    heading_rad: Array
    speed_m_s: Array
    step_m: Array
    turn_radius_m: float
    horizon: int
    samples_per_step: int
    weights: ObjectiveWeights
    ref_ne_m: Array | None = None
    ref_weight: Array | None = None

    @property
    def n_uav(self) -> int:
        """Number of UAVs planned for."""
        return len(self.pos_ne_m)

    @property
    def dpsi_max_rad(self) -> Array:
        """Largest heading change per step for each UAV (L / R_min)."""
        return self.step_m / self.turn_radius_m


@dataclass(frozen=True)
class Evaluation:
    """J and its parts for a batch of candidates, shape (B,) each."""

    j: Array
    violations: Array
    reward: Array
    jc1: Array
    jc2: Array
    cost: Array
    terminal: Array
    tracking: Array

    def penalized_cost(self) -> Array:
        """What the optimizers minimize: -J, plus a large penalty per violation."""
        return -self.j + VIOLATION_PENALTY * self.violations


class UnionScratch:
    """A reusable owner table for footprint unions (one per planner; not thread-shared)."""

    def __init__(self) -> None:
        self._owner = np.zeros(0, dtype=np.int32)

    def table(self, size: int) -> NDArray[np.int32]:
        """An int32 table of at least `size` entries (contents arbitrary)."""
        if self._owner.size < size:
            self._owner = np.zeros(size, dtype=np.int32)
        return self._owner


def union_sum(
    keys: NDArray[np.int64], values: Array, n_keys: int, scratch: UnionScratch | None = None
) -> Array:
    """Per row of keys (B, M), the sum of values over its distinct keys.

    An owner table: every entry writes its id at (row, key); exactly one writer per distinct
    (row, key) survives, and only that entry's value is summed. values has the shape of keys.
    """
    b, m = keys.shape
    flat = (np.arange(b, dtype=np.int64)[:, None] * n_keys + keys).reshape(-1)
    ids = np.arange(b * m, dtype=np.int32)
    table = (scratch or UnionScratch()).table(b * n_keys)
    table[flat] = ids
    first = table[flat] == ids
    return np.where(first.reshape(b, m), values, 0.0).sum(axis=1)


@dataclass(frozen=True)
class _Padded:
    """The problem's layers on the padded grid, built once per decision."""

    grid: PaddedGrid
    value: Array
    hormone: Array
    terminal: Array
    flat_full: NDArray[np.int64]
    flat_delta: NDArray[np.int64]
    reach: int
    overlap: bool


def _padded(problem: SearchProblem) -> _Padded:
    cached = problem.__dict__.get("_padded_cache")
    if cached is not None:
        return cached
    pad = problem.swath.reach + 2
    grid = PaddedGrid(problem.area, pad)
    flat_full, flat_delta = problem.swath.flat_offsets(grid.cols)
    out = _Padded(
        grid=grid,
        value=grid.embed(problem.cell_value),
        hormone=grid.embed(problem.hormone),
        terminal=grid.embed(problem.terminal, fill="edge"),
        flat_full=flat_full,
        flat_delta=flat_delta,
        reach=problem.swath.reach,
        overlap=uavs_may_overlap(problem),
    )
    problem.__dict__["_padded_cache"] = out
    return out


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


def uavs_may_overlap(problem: SearchProblem) -> bool:
    """Whether two UAVs' footprints could meet within the horizon (else no union is needed)."""
    n = problem.n_uav
    if n < 2:
        return False
    reach = problem.horizon * problem.step_m + problem.weights.footprint_diameter_m
    d = np.linalg.norm(problem.pos_ne_m[:, None] - problem.pos_ne_m[None], axis=-1)
    limit = reach[:, None] + reach[None, :] + 2.0 * problem.area.cell_size_m
    return bool(np.any(np.triu(d < limit, 1)))


def evaluate(problem: SearchProblem, u: Array, scratch: UnionScratch | None = None) -> Evaluation:
    """J and violations for candidates u (B, N*p)."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    b = u.shape[0]
    n, p = problem.n_uav, problem.horizon
    s = problem.samples_per_step
    w = problem.weights
    pad = _padded(problem)
    tracks = candidate_tracks(problem, u)
    cs = problem.area.cell_size_m
    ci, cj = vertex_index(tracks.samples_ne_m, cs)
    base = pad.grid.index(ci, cj, pad.reach)  # (B, N, p*S)
    # JT + JF + coverage over the union of every footprint of the candidate (erratum
    # 6.43/6.44). Within one UAV's track the swath stencil lists each cell once; across UAVs a
    # cell is counted once by the owner table whenever two UAVs could meet.
    entries = swath_entries(base, ci, cj, pad.flat_full, pad.flat_delta).reshape(b, -1)
    vals = pad.value[entries]
    reward = union_sum(entries, vals, pad.grid.size, scratch) if pad.overlap else vals.sum(1)
    # JC1: hormone along the whole track (erratum 6.45: sum, not a telescoping difference)
    h_pts = pad.hormone[base[:, :, s - 1 :: s]]
    now = problem.pos_ne_m
    now_idx = pad.grid.index(
        np.floor(now[:, 0] / cs).astype(np.int64), np.floor(now[:, 1] / cs).astype(np.int64), 0
    )
    jc1 = (pad.hormone[now_idx][None, :, None] - h_pts).sum(axis=(1, 2))
    # JC2: penalize close, same-heading pairs of distinct UAVs (erratum 6.47)
    if n > 1:
        ii, jj = np.triu_indices(n, 1)
        pts = tracks.points_ne_m
        d = np.linalg.norm(pts[:, ii] - pts[:, jj], axis=-1)
        theta = tracks.headings_rad[:, ii] - tracks.headings_rad[:, jj]
        f_o = np.exp(-w.r0 * d / w.footprint_diameter_m) * 0.5 * (1.0 + np.cos(theta))
        jc2 = -f_o.sum(axis=(1, 2))
    else:
        jc2 = np.zeros(b)
    # C: flight time (6.49, constant at fixed speed) plus the turn cost that makes it useful
    turn = np.abs(u.reshape(b, n, p)) * problem.dpsi_max_rad[None, :, None]
    flight_s = float(np.sum(problem.step_m / problem.speed_m_s)) * p
    cost = flight_s + w.turn_cost_s_per_rad * turn.sum(axis=(1, 2))
    # terminal value at each UAV's end cell (the border repeats the edge values)
    end = base[:, :, -1]
    terminal = pad.terminal[np.arange(n)[None, :], end].sum(axis=1)
    # coverage completion: squared distance to the sweep reference, in steps^2
    if problem.ref_ne_m is not None and problem.ref_weight is not None and w.w_track > 0.0:
        err = np.sum((tracks.points_ne_m - problem.ref_ne_m[None]) ** 2, axis=-1)
        err = err / problem.step_m[None, :, None] ** 2
        tracking = -(err.sum(axis=2) * problem.ref_weight[None, :]).sum(axis=1)
    else:
        tracking = np.zeros(b)
    viol = violations(problem, tracks)
    j = reward + w.w3 * (jc1 + w.alpha_c * jc2) - w.w4 * cost + terminal + w.w_track * tracking
    return Evaluation(
        j=j,
        violations=viol,
        reward=reward,
        jc1=jc1,
        jc2=jc2,
        cost=cost,
        terminal=terminal,
        tracking=tracking,
    )


def penalized(
    problem: SearchProblem, scratch: UnionScratch | None = None
) -> Callable[[Array], Array]:
    """The DE objective: u (B, N*p) -> -J + penalty * violations."""
    table = scratch or UnionScratch()

    def fn(u: Array) -> Array:
        return evaluate(problem, u, table).penalized_cost()

    return fn

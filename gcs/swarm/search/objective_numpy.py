"""The numpy reference of J (6.41-6.49, errata fixed): batched over candidates, whole arrays.

Kept as the definition the compiled kernel (objective_compiled.py) is tested against, and
selectable with search.objective_backend = "numpy". What J is, and which errata it fixes, is
in gcs/swarm/search/objective.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.swarm.search.geometry import PaddedGrid, vertex_index
from gcs.swarm.search.problem import Evaluation, SearchProblem, UnionScratch

Array = NDArray[np.float64]


def union_sum(
    keys: NDArray[np.int64], values: Array, n_keys: int, scratch: UnionScratch | None = None
) -> Array:
    """Per row of keys (B, M), the sum of values over its distinct keys.

    An owner table: every entry writes its id at (row, key); exactly one writer per distinct
    (row, key) survives, and only that entry's value is summed. values has the shape of keys.
    """
    b, m = keys.shape
    scratch = scratch or UnionScratch()
    offset, ids = scratch.index(b, m, n_keys)
    flat = (offset + keys).reshape(-1)
    table = scratch.table(b * n_keys)
    table[flat] = ids
    first = table[flat] == ids
    return np.where(first.reshape(b, m), values, 0.0).sum(axis=1)


@dataclass(frozen=True)
class _Context:
    """Everything per decision that evaluate() needs, precomputed once (flat, padded arrays)."""

    grid: PaddedGrid
    value: Array
    hormone: Array
    terminal: Array
    flat_full: NDArray[np.int64]
    flat_delta: NDArray[np.int64]
    lo: int
    hi_ij: NDArray[np.int64]
    zero_cell: int
    pair_inc: Array
    blocked: NDArray[np.bool_]
    r_origin: Array
    r_inv: float
    r_max: Array
    r_cols: int
    circ_c: NDArray[np.complex128]
    flight_s: Array
    ref_c: NDArray[np.complex128] | None
    ref_scale: Array
    pair_i: NDArray[np.int64]
    pair_j: NDArray[np.int64]
    h_now: Array
    term_offset: NDArray[np.int64]
    move_lut: NDArray[np.int64]


def _context(problem: SearchProblem) -> _Context:
    cached = problem.__dict__.get("_ctx_cache")
    if cached is not None:
        return cached
    reach = problem.swath.reach
    pad = 2 * reach + 1
    grid = PaddedGrid(problem.area, pad)
    flat_full, flat_delta = problem.swath.flat_offsets(grid.cols)
    # the raster with a blocked one-cell border, so clamped indices land on "forbidden"
    blocked = problem.raster.padded_blocked
    origin = problem.raster.origin_ne_m
    res = problem.raster.res_m
    theta = 2.0 * np.pi * np.arange(1, 13) / 12.0
    fwd = problem.turn_radius_m * np.sin(theta)
    side = problem.turn_radius_m * (1.0 - np.cos(theta))
    ii, jj = np.triu_indices(problem.n_uav, 1)
    hormone = grid.embed(problem.hormone)
    now = problem.pos_ne_m
    vi, vj = vertex_index(now, problem.area.cell_size_m)
    now_idx = grid.index(vi, vj, reach)
    # padding entries of the delta stencil get an offset so large that clamping sends them to
    # the zero cell appended after the grid (zero_cell)
    zero_cell = grid.size
    real = np.arange(flat_delta.shape[1])[None, :] < problem.swath.delta_len[:, None]
    flat_delta = np.where(real, flat_delta, 1 << 40)
    w = problem.weights
    ref_c = None
    ref_scale = np.zeros(problem.n_uav)
    if problem.ref_ne_m is not None and problem.ref_weight is not None and w.w_track > 0.0:
        ref_c = problem.ref_ne_m[..., 0] + 1j * problem.ref_ne_m[..., 1]
        ref_scale = problem.ref_weight / problem.step_m**2
    out = _Context(
        grid=grid,
        value=np.append(grid.embed(problem.cell_value).reshape(-1), 0.0),
        hormone=hormone,
        terminal=grid.embed(problem.terminal, fill="edge").reshape(-1),
        flat_full=flat_full,
        flat_delta=flat_delta,
        lo=-reach - 1,
        hi_ij=np.array([problem.area.cells_x + reach, problem.area.cells_y + reach]),
        zero_cell=zero_cell,
        pair_inc=_pair_incidence(problem.n_uav, ii, jj),
        blocked=blocked.reshape(-1),
        r_origin=np.array([origin[0] - res, origin[1] - res]),
        r_inv=1.0 / res,
        r_max=np.array([blocked.shape[0] - 1, blocked.shape[1] - 1], dtype=float),
        r_cols=blocked.shape[1],
        # left and right loiter circles, as (forward + i side) offsets in the body frame
        circ_c=np.concatenate([fwd, fwd]) + 1j * np.concatenate([side, -side]),
        flight_s=(problem.step_m / problem.speed_m_s * problem.horizon)[None, :],
        ref_c=ref_c,
        ref_scale=ref_scale[None, :],
        pair_i=ii,
        pair_j=jj,
        h_now=hormone[now_idx],
        term_offset=np.arange(problem.n_uav, dtype=np.int64) * grid.size,
        move_lut=_move_lut(grid.cols),
    )
    problem.__dict__["_ctx_cache"] = out
    return out


def _move_lut(cols: int) -> NDArray[np.int64]:
    """Flat-index step (di * cols + dj, shifted by cols + 1) -> stencil move 3 di + dj + 4."""
    lut = np.full(2 * cols + 3, 4, dtype=np.int64)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            lut[di * cols + dj + cols + 1] = 3 * di + dj + 4
    return lut


def _raster_hits(ctx: _Context, z: NDArray[np.complex128]) -> NDArray[np.bool_]:
    """Forbidden-raster lookups for points north + i east (any shape)."""
    zr = np.ascontiguousarray(z).view(np.float64).reshape(*z.shape, 2)
    # clamp in floats, then truncate: for values >= 0 truncation is floor, and anything
    # below the first row/column clamps to it either way (fmax/fmin: NaN lands on row 0)
    rc = np.fmin(np.fmax((zr - ctx.r_origin) * ctx.r_inv, 0.0), ctx.r_max).astype(np.int64)
    return ctx.blocked[rc[..., 0] * ctx.r_cols + rc[..., 1]]


def _pair_incidence(n: int, ii: NDArray[np.int64], jj: NDArray[np.int64]) -> Array:
    """(pairs, N): 1 at both members of each pair (splits a pair term between its UAVs)."""
    inc = np.zeros((len(ii), n))
    inc[np.arange(len(ii)), ii] = 1.0
    inc[np.arange(len(ii)), jj] = 1.0
    return inc


def evaluate_numpy(
    problem: SearchProblem, u: Array, scratch: UnionScratch | None = None
) -> Evaluation:
    """J and violations for candidates u (B, N*p) (the hot path of every planner)."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    b = u.shape[0]
    n, p = problem.n_uav, problem.horizon
    s = problem.samples_per_step
    w = problem.weights
    ctx = _context(problem)
    # the candidates' arcs, split into s sub-arcs per step (geometry.arc_track, inlined:
    # headings as unit complex numbers, so one exp per step replaces a cos and sin per sample)
    dpsi = u.reshape(b, n, p) * problem.dpsi_max_rad[:, None]
    sub = dpsi * (1.0 / s)
    rot = np.exp(1j * sub)  # (B, N, p): rotation per sub-arc
    chord = (problem.step_m / s)[:, None] * np.sinc(sub * (0.5 / np.pi))
    half = np.exp(0.5j * sub) * chord  # mid-heading rotation times chord length
    if s > 1:
        rot = np.repeat(rot, s, axis=2)
        half = np.repeat(half, s, axis=2)
    head = np.exp(1j * problem.heading_rad)[:, None] * np.cumprod(rot, axis=2)  # end headings
    step_c = head * (half / rot)  # chord * e^(i mid heading) of each sub-arc
    z = (problem.pos_ne_m[:, 0] + 1j * problem.pos_ne_m[:, 1])[:, None] + np.cumsum(step_c, 2)
    zr = z.view(np.float64).reshape(b, n, -1, 2)  # (B, N, M, [north, east]), no copy
    h_end = problem.heading_rad[:, None] + np.cumsum(np.repeat(sub, s, axis=2), axis=2)
    # footprint cells: vertex of each sample, full disc at the first, deltas after
    v = np.floor(zr * (1.0 / problem.area.cell_size_m) + 0.5).astype(np.int64)
    v = np.minimum(np.maximum(v, ctx.lo), ctx.hi_ij) + ctx.grid.pad
    cols = ctx.grid.cols
    base = v[..., 0] * cols + v[..., 1]
    # a sample moves at most one vertex per axis (sub-arcs <= one cell): one diff of the flat
    # index, looked up, gives the delta stencil's move index 3 * di + dj + 4
    move = ctx.move_lut[np.diff(base, axis=2) + (cols + 1)]
    first = base[:, :, :1, None] + ctx.flat_full
    rest = base[:, :, 1:, None] + ctx.flat_delta[move]
    # the delta stencil's padding carries a huge offset: clamped, it lands on the zero cell
    # appended after the grid, so it adds nothing to any sum and shares no real cell's key
    entries = np.minimum(
        np.concatenate([first.reshape(b, n, -1), rest.reshape(b, n, -1)], axis=2), ctx.zero_cell
    )
    values = ctx.value[entries]  # (B, N, K): every new footprint cell of each UAV's track
    # JT + JF + coverage over the union of every footprint of the candidate (erratum
    # 6.43/6.44): the owner table counts each cell once per candidate (a turning track
    # re-enters cells a step or two back; UAVs share cells); per UAV, its own new cells less an
    # equal share of what the union removed.
    if w.footprint_union:
        own = values.sum(axis=2)
        keys = entries.reshape(b, -1)
        reward = union_sum(keys, values.reshape(b, -1), ctx.zero_cell + 1, scratch)
        own = own - ((own.sum(axis=1) - reward) / n)[:, None]
    else:  # 6.43/6.44 as printed: each UAV's own union, summed over the UAVs
        keys = entries.reshape(b * n, -1)
        own = union_sum(keys, values.reshape(b * n, -1), ctx.zero_cell + 1, scratch)
        own = own.reshape(b, n)
        reward = own.sum(axis=1)
    zp = z[:, :, s - 1 :: s]  # track points
    # JC1: hormone along the whole track (erratum 6.45: sum, not a telescoping difference)
    jc1_u = (ctx.h_now[None, :, None] - ctx.hormone[base[:, :, s - 1 :: s]]).sum(axis=2)
    # JC2: penalize close, same-heading pairs of distinct UAVs (erratum 6.47), half to each
    jc2_u = np.zeros((b, n))
    if n > 1:
        ii, jj = ctx.pair_i, ctx.pair_j
        psi_pts = h_end[:, :, s - 1 :: s]
        d = np.abs(zp[:, ii] - zp[:, jj])
        theta = psi_pts[:, ii] - psi_pts[:, jj]
        f_o = np.exp(d * (-w.r0 / w.footprint_diameter_m)) * (0.5 + 0.5 * np.cos(theta))
        jc2_u = -0.5 * (f_o.sum(axis=2) @ ctx.pair_inc)
    # C: flight time (6.49, constant at fixed speed) plus the turn cost that makes it useful
    cost_u = ctx.flight_s + w.turn_cost_s_per_rad * np.abs(dpsi).sum(axis=2)
    # terminal value at each UAV's end cell (the border repeats the edge values)
    term_u = ctx.terminal[ctx.term_offset[None, :] + base[:, :, -1]]
    # coverage completion: squared distance to the sweep reference, in steps^2
    if ctx.ref_c is not None:
        dz = zp - ctx.ref_c
        track_u = -(np.square(dz.real) + np.square(dz.imag)).sum(axis=2) * ctx.ref_scale
    else:
        track_u = np.zeros((b, n))
    # constraints: forbidden samples; a final pose whose two loiter circles are both blocked
    # (circle points: end position + end heading (unit complex) x (forward + i side) offsets)
    circles = z[:, :, -1:] + head[:, :, -1:] * ctx.circ_c
    m = z.shape[2]
    hits = _raster_hits(ctx, np.concatenate([z, circles], axis=2))
    count, circ = hits[:, :, :m].sum(axis=2), hits[:, :, m:]
    half_c = len(ctx.circ_c) // 2
    trapped = circ[:, :, :half_c].any(axis=2) & circ[:, :, half_c:].any(axis=2)
    viol_u = (count + trapped).astype(float)
    j_u = own + w.w3 * (jc1_u + w.alpha_c * jc2_u) - w.w4 * cost_u + term_u + w.w_track * track_u
    jc1, jc2, cost = jc1_u.sum(axis=1), jc2_u.sum(axis=1), cost_u.sum(axis=1)
    terminal, tracking, viol = term_u.sum(axis=1), track_u.sum(axis=1), viol_u.sum(axis=1)
    j = j_u.sum(axis=1)
    return Evaluation(
        j=j,
        violations=viol,
        reward=reward,
        jc1=jc1,
        jc2=jc2,
        cost=cost,
        terminal=terminal,
        tracking=tracking,
        j_uav=j_u,
        violations_uav=viol_u,
    )

"""J (6.41-6.49, errata fixed) as one compiled pass over the candidates (numba).

The numpy reference (objective_numpy.py) spends most of its time in numpy's per-call overhead:
a batch of 24 candidates x 4 UAVs is a few thousand numbers per array, and an evaluation is
~60 array operations. Here one loop per candidate and UAV integrates the arcs, gathers the
footprint cells, forms the union (a stamp per cell instead of an owner table; with
footprint_union off, one union per UAV, summed) and scores every
term, with the same arithmetic in the same order wherever numpy's is sequential (cumulative
sums and products); sums numpy does pairwise may differ in the last bits.

On the unpadded grid: a footprint cell outside the area is worth nothing, as on the reference's
zero border; the terminal value repeats the edge (its "edge" border); the hormone outside is 0.
The kernel is compiled (or loaded from numba's cache) by warm_up(), which the search controller
calls when it is built, so no decision waits for a compiler.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from gcs.swarm.search.problem import VIOLATION_PENALTY, Evaluation, SearchProblem, UnionScratch

Array = NDArray[np.float64]

_N_CIRCLE = 12  # loiter-circle points per side (as escape_circles)


@dataclass(frozen=True)
class _Context:
    """Per-decision arrays for the kernel, C-contiguous and of fixed dtypes (one signature)."""

    pose: Array  # (N, 5): north, east, heading, step, dpsi_max
    flight_s: Array
    value: Array
    hormone: Array
    terminal: Array
    full: NDArray[np.int64]
    delta: NDArray[np.int64]
    delta_len: NDArray[np.int64]
    blocked: NDArray[np.bool_]
    raster: Array  # origin north, origin east, 1 / res, max row, max col (of the padded raster)
    circ: Array  # (2 * _N_CIRCLE, 2) forward, side offsets of the loiter circles
    ref: Array
    ref_scale: Array
    h_now: Array
    scalars: Array  # cells_x, cells_y, 1 / cell size, s, p, w3, w4, alpha_c, r0 / D, turn,
    # w_track, union (1) or per-UAV (0) footprint sum


def _context(problem: SearchProblem) -> _Context:
    cached = problem.__dict__.get("_compiled_ctx")
    if cached is not None:
        return cached
    area, w = problem.area, problem.weights
    n, p = problem.n_uav, problem.horizon
    blocked = problem.raster.padded_blocked
    rows, cols = blocked.shape
    origin, res = problem.raster.origin_ne_m, problem.raster.res_m
    theta = 2.0 * np.pi * np.arange(1, _N_CIRCLE + 1) / _N_CIRCLE
    fwd = problem.turn_radius_m * np.sin(theta)
    side = problem.turn_radius_m * (1.0 - np.cos(theta))
    ref = np.zeros((n, p, 2))
    ref_scale = np.zeros(n)
    if problem.ref_ne_m is not None and problem.ref_weight is not None and w.w_track > 0.0:
        ref = np.ascontiguousarray(problem.ref_ne_m, dtype=float)
        ref_scale = problem.ref_weight / problem.step_m**2
    hormone = np.ascontiguousarray(problem.hormone, dtype=float)
    vi = np.floor(problem.pos_ne_m[:, 0] / area.cell_size_m + 0.5).astype(np.int64)
    vj = np.floor(problem.pos_ne_m[:, 1] / area.cell_size_m + 0.5).astype(np.int64)
    inside = (vi >= 0) & (vi < area.cells_x) & (vj >= 0) & (vj < area.cells_y)
    h_now = np.where(inside, hormone[np.where(inside, vi * area.cells_y + vj, 0)], 0.0)
    sw = problem.swath
    out = _Context(
        pose=np.ascontiguousarray(
            np.column_stack(
                [problem.pos_ne_m, problem.heading_rad, problem.step_m, problem.dpsi_max_rad]
            ),
            dtype=float,
        ),
        flight_s=np.ascontiguousarray(problem.step_m / problem.speed_m_s * p, dtype=float),
        value=np.ascontiguousarray(problem.cell_value, dtype=float),
        hormone=hormone,
        terminal=np.ascontiguousarray(problem.terminal, dtype=float).reshape(n, -1),
        full=np.ascontiguousarray(sw.full, dtype=np.int64),
        delta=np.ascontiguousarray(sw.delta, dtype=np.int64),
        delta_len=np.ascontiguousarray(sw.delta_len, dtype=np.int64),
        blocked=np.ascontiguousarray(blocked.reshape(-1)),
        raster=np.array(
            [origin[0] - res, origin[1] - res, 1.0 / res, rows - 1, cols - 1], dtype=float
        ),
        circ=np.ascontiguousarray(
            np.stack([np.concatenate([fwd, fwd]), np.concatenate([side, -side])], axis=-1)
        ),
        ref=ref,
        ref_scale=np.ascontiguousarray(ref_scale, dtype=float),
        h_now=np.ascontiguousarray(h_now, dtype=float),
        scalars=np.array(
            [
                area.cells_x,
                area.cells_y,
                1.0 / area.cell_size_m,
                problem.samples_per_step,
                p,
                w.w3,
                w.w4,
                w.alpha_c,
                w.r0 / w.footprint_diameter_m,
                w.turn_cost_s_per_rad,
                w.w_track,
                1.0 if w.footprint_union else 0.0,
            ],
            dtype=float,
        ),
    )
    problem.__dict__["_compiled_ctx"] = out
    return out


@njit(cache=True, nogil=True, inline="always")
def _hit(n: float, e: float, blocked: NDArray[np.bool_], raster: Array) -> bool:
    """Forbidden-raster lookup as the reference: clamp in floats (NaN to row 0), truncate."""
    x = (n - raster[0]) * raster[2]
    y = (e - raster[1]) * raster[2]
    x = x if x >= 0.0 else 0.0  # also NaN -> 0, as np.fmax
    y = y if y >= 0.0 else 0.0
    x = x if x <= raster[3] else raster[3]
    y = y if y <= raster[4] else raster[4]
    return blocked[int(x) * (int(raster[4]) + 1) + int(y)]


@njit(cache=True, nogil=True, error_model="numpy")
def _kernel(
    u: Array,
    pose: Array,
    flight_s: Array,
    value: Array,
    hormone: Array,
    terminal: Array,
    full: NDArray[np.int64],
    delta: NDArray[np.int64],
    delta_len: NDArray[np.int64],
    blocked: NDArray[np.bool_],
    raster: Array,
    circ: Array,
    ref: Array,
    ref_scale: Array,
    h_now: Array,
    scalars: Array,
    stamps: NDArray[np.int64],
    stamp0: int,
    parts: Array,
    reward: Array,
    pen: Array,
    points: NDArray[np.complex128],
) -> None:
    """Per candidate and UAV: own reward, JC1, JC2, C, terminal, tracking, violations, J.

    Fills (outputs passed in, so nothing is boxed on return) parts (B, 8, N): own share of the
    union reward, JC1, JC2, C, terminal, tracking, violations, J; the union reward (B,);
    -J + penalty * violations (B, N); and the track points (B, N, p) as north + i east.
    """
    b_n = u.shape[0]
    n = pose.shape[0]
    cx, cy = int(scalars[0]), int(scalars[1])
    inv_cs, s, p = scalars[2], int(scalars[3]), int(scalars[4])
    w3, w4, alpha_c, r0_d, turn, w_track = (
        scalars[5],
        scalars[6],
        scalars[7],
        scalars[8],
        scalars[9],
        scalars[10],
    )
    union = scalars[11] != 0.0
    th = np.empty((n, p), dtype=np.complex128)  # unit headings at the track points
    inv_s = 1.0 / s
    n_circ = circ.shape[0]
    half_c = n_circ // 2
    for b in range(b_n):
        stamp = stamp0 + b * n  # union: one stamp per candidate; per UAV: one per UAV
        tp = points[b]
        for i in range(n):
            parts[b, 2, i] = 0.0  # JC2 accumulates over pairs
        rew = 0.0
        for i in range(n):
            z0 = complex(pose[i, 0], pose[i, 1])
            psi0, step, dmax = pose[i, 2], pose[i, 3], pose[i, 4]
            head = complex(math.cos(psi0), math.sin(psi0))
            if not union:
                stamp = stamp0 + b * n + i
            acc = 0j
            own = fresh = jc1 = track = 0.0
            abs_turn = 0.0
            count = 0
            pvi = pvj = 0
            z = z0
            for k in range(p):
                dpsi = u[b, i * p + k] * dmax
                abs_turn += abs(dpsi)
                sub = dpsi * inv_s
                # e^(i sub / 2): the mid-arc rotation; its square is the rotation per sub-arc
                c2, s2 = math.cos(0.5 * sub), math.sin(0.5 * sub)
                rot = complex(c2 * c2 - s2 * s2, 2.0 * c2 * s2)
                chord = (step * inv_s) * (s2 / (0.5 * sub) if sub != 0.0 else 1.0)
                hr = complex(c2 * chord, -s2 * chord)  # chord e^(i sub / 2) / e^(i sub)
                for m in range(s):
                    head = head * rot
                    acc = acc + head * hr
                    z = z0 + acc
                    if _hit(z.real, z.imag, blocked, raster):
                        count += 1
                    vi = math.floor(z.real * inv_cs + 0.5)
                    vj = math.floor(z.imag * inv_cs + 0.5)
                    if k == 0 and m == 0:  # the full disc at the first sample
                        for t in range(full.shape[0]):
                            ci, cj = vi + full[t, 0], vj + full[t, 1]
                            if 0 <= ci < cx and 0 <= cj < cy:
                                c = ci * cy + cj
                                val = value[c]
                                own += val
                                if stamps[c] != stamp:
                                    stamps[c] = stamp
                                    rew += val
                                    fresh += val
                    else:  # the cells the disc gains by its move
                        di = min(max(vi - pvi, -1), 1)
                        dj = min(max(vj - pvj, -1), 1)
                        mv = 3 * (di + 1) + dj + 1
                        for t in range(delta_len[mv]):
                            ci, cj = vi + delta[mv, t, 0], vj + delta[mv, t, 1]
                            if 0 <= ci < cx and 0 <= cj < cy:
                                c = ci * cy + cj
                                val = value[c]
                                own += val
                                if stamps[c] != stamp:
                                    stamps[c] = stamp
                                    rew += val
                                    fresh += val
                    pvi, pvj = vi, vj
                # track point k: hormone (JC1), reference distance, pair terms later
                hv = hormone[vi * cy + vj] if (0 <= vi < cx and 0 <= vj < cy) else 0.0
                jc1 += h_now[i] - hv
                tp[i, k] = z
                th[i, k] = head
                dz = z - complex(ref[i, k, 0], ref[i, k, 1])
                track += dz.real * dz.real + dz.imag * dz.imag
            # terminal value at the end cell (edge-clamped), loiter circles at the end pose
            ti = min(max(pvi, 0), cx - 1)
            tj = min(max(pvj, 0), cy - 1)
            # trapped: some point of each circle is blocked (the left is checked only if the
            # right one is blocked, and each side stops at its first blocked point)
            trapped = False
            for c in range(half_c):
                q = z + head * complex(circ[c, 0], circ[c, 1])
                if _hit(q.real, q.imag, blocked, raster):
                    trapped = True
                    break
            if trapped:
                trapped = False
                for c in range(half_c, n_circ):
                    q = z + head * complex(circ[c, 0], circ[c, 1])
                    if _hit(q.real, q.imag, blocked, raster):
                        trapped = True
                        break
            parts[b, 0, i] = own if union else fresh
            parts[b, 1, i] = jc1
            parts[b, 3, i] = flight_s[i] + turn * abs_turn
            parts[b, 4, i] = terminal[i, ti * cy + tj]
            parts[b, 5, i] = -track * ref_scale[i]
            parts[b, 6, i] = count + (1 if trapped else 0)
        reward[b] = rew
        # JC2 over distinct pairs, half to each member
        for i in range(n):
            for j in range(i + 1, n):
                f_sum = 0.0
                for k in range(p):
                    d = abs(tp[i, k] - tp[j, k])
                    cos_theta = (th[i, k] * th[j, k].conjugate()).real
                    f_sum += math.exp(d * (-r0_d)) * (0.5 + 0.5 * cos_theta)
                parts[b, 2, i] += f_sum
                parts[b, 2, j] += f_sum
        share = 0.0
        if union:  # each UAV's own cells less an equal share of what the union removed
            own_sum = 0.0
            for i in range(n):
                own_sum += parts[b, 0, i]
            share = (own_sum - rew) / n
        for i in range(n):
            parts[b, 0, i] -= share
            parts[b, 2, i] *= -0.5
            parts[b, 7, i] = (
                parts[b, 0, i]
                + w3 * (parts[b, 1, i] + alpha_c * parts[b, 2, i])
                - w4 * parts[b, 3, i]
                + parts[b, 4, i]
                + w_track * parts[b, 5, i]
            )
            pen[b, i] = -parts[b, 7, i] + VIOLATION_PENALTY * parts[b, 6, i]


def _run(
    problem: SearchProblem, u: Array, scratch: UnionScratch | None
) -> tuple[Array, Array, Array, NDArray[np.complex128]]:
    ctx = _context(problem)
    u = np.ascontiguousarray(np.atleast_2d(u), dtype=float)
    if u.shape[1] != problem.n_uav * problem.horizon:
        raise ValueError(f"u: expected {problem.n_uav * problem.horizon} columns, got {u.shape[1]}")
    table = scratch or UnionScratch()
    stamps = table.stamp_table(problem.area.n_cells)
    stamp0 = table.next_stamp
    b, n = u.shape[0], problem.n_uav
    table.next_stamp += b * n
    parts = np.empty((b, 8, n))
    reward = np.empty(b)
    pen = np.empty((b, n))
    points = np.empty((b, n, problem.horizon), dtype=np.complex128)
    _kernel(
        u,
        ctx.pose,
        ctx.flight_s,
        ctx.value,
        ctx.hormone,
        ctx.terminal,
        ctx.full,
        ctx.delta,
        ctx.delta_len,
        ctx.blocked,
        ctx.raster,
        ctx.circ,
        ctx.ref,
        ctx.ref_scale,
        ctx.h_now,
        ctx.scalars,
        stamps,
        stamp0,
        parts,
        reward,
        pen,
        points,
    )
    return parts, reward, pen, points


def penalized_uav_compiled(
    problem: SearchProblem, u: Array, scratch: UnionScratch | None = None
) -> Array:
    """(B, N) per-UAV -J + penalty * violations, without building an Evaluation (the DE path)."""
    return _run(problem, u, scratch)[2]


def evaluate_compiled(
    problem: SearchProblem, u: Array, scratch: UnionScratch | None = None
) -> Evaluation:
    """J and violations for candidates u (B, N*p), as objective_numpy.evaluate_numpy."""
    parts, reward, _, _ = _run(problem, u, scratch)
    return Evaluation(
        j=parts[:, 7].sum(axis=1),
        violations=parts[:, 6].sum(axis=1),
        reward=reward,
        jc1=parts[:, 1].sum(axis=1),
        jc2=parts[:, 2].sum(axis=1),
        cost=parts[:, 3].sum(axis=1),
        terminal=parts[:, 4].sum(axis=1),
        tracking=parts[:, 5].sum(axis=1),
        j_uav=parts[:, 7].copy(),
        violations_uav=parts[:, 6].copy(),
    )


def warm_up() -> None:
    """Compile the kernel (or load it from numba's cache) on a one-UAV, one-step toy problem.

    Every real call has the same argument types, so later calls never compile.
    """
    cells = np.zeros(4)
    _kernel(
        np.zeros((1, 1)),
        np.array([[0.0, 0.0, 0.0, 100.0, 0.1]]),
        np.ones(1),
        cells,
        cells,
        np.zeros((1, 4)),
        np.zeros((1, 2), dtype=np.int64),
        np.zeros((9, 1, 2), dtype=np.int64),
        np.zeros(9, dtype=np.int64),
        np.zeros(4, dtype=bool),
        np.array([-1.0, -1.0, 1.0, 1.0, 1.0]),
        np.zeros((2, 2)),
        np.zeros((1, 1, 2)),
        np.zeros(1),
        np.zeros(1),
        np.array([2.0, 2.0, 0.01, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]),
        np.zeros(4, dtype=np.int64),
        1,
        np.empty((1, 8, 1)),
        np.empty(1),
        np.empty((1, 1)),
        np.empty((1, 1, 1), dtype=np.complex128),
    )


def violations_and_points_compiled(
    problem: SearchProblem, u: Array, scratch: UnionScratch | None = None
) -> tuple[Array, Array]:
    """(B,) violations and (B, N, p, 2) track points of candidates u, in one pass."""
    parts, _, _, points = _run(problem, u, scratch)
    return parts[:, 6].sum(axis=1), np.stack([points.real, points.imag], axis=-1)

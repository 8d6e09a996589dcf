"""Geometry for the search planners: turn-limited arcs, footprint stencils, forbidden rasters.

Headings are compass angles psi (radians from north, clockwise), so a unit direction is
(cos psi, sin psi) in (north, east). A track step is a constant-curvature arc of length L whose
heading change |dpsi| <= L / R_min: that is exactly "never turns tighter than R_min" (6.35 with
the minimum turning radius), so every candidate the optimizers can express is flyable.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.world import AreaConfig, ThreatZone

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class ArcTrack:
    """Track points and dense samples of turn-limited arcs, batched over leading axes.

    Shapes for a batch B of tracks with p steps and S samples per step:
    points_ne_m (B, p, 2), headings_rad (B, p), samples_ne_m (B, p*S, 2) (the last sample of a
    step is its track point).
    """

    points_ne_m: Array
    headings_rad: Array
    samples_ne_m: Array


def arc_track(
    pos_ne_m: ArrayLike,
    heading_rad: ArrayLike,
    dpsi_rad: ArrayLike,
    step_m: ArrayLike,
    samples_per_step: int = 1,
) -> ArcTrack:
    """Integrate p arcs from (pos, heading): dpsi has shape (B, p); pos (B, 2); heading (B,).

    Each arc is split into samples_per_step equal sub-arcs (exact: a circular arc is the
    concatenation of its pieces), so one vectorized pass gives samples and track points.
    """
    pos = np.asarray(pos_ne_m, dtype=float)
    psi0 = np.asarray(heading_rad, dtype=float)
    dpsi = np.asarray(dpsi_rad, dtype=float)
    s = int(samples_per_step)
    step = np.broadcast_to(np.asarray(step_m, dtype=float), psi0.shape)
    sub = np.repeat(dpsi / s, s, axis=-1) if s > 1 else dpsi
    h_end = psi0[..., None] + np.cumsum(sub, axis=-1)
    h_mid = h_end - 0.5 * sub
    chord = (step[..., None] / s) * np.sinc(sub / (2.0 * np.pi))
    disp = np.stack([chord * np.cos(h_mid), chord * np.sin(h_mid)], axis=-1)
    samples = pos[..., None, :] + np.cumsum(disp, axis=-2)
    return ArcTrack(
        points_ne_m=samples[..., s - 1 :: s, :],
        headings_rad=h_end[..., s - 1 :: s],
        samples_ne_m=samples,
    )


def vertex_disc_stencil(radius_m: float, cell_size_m: float) -> IntArray:
    """(k, 2) offsets (di, dj) of the cells whose centres lie within radius of a grid vertex.

    Cell (v_i + di, v_j + dj) has its centre at ((di + 1/2) cs, (dj + 1/2) cs) from vertex
    (v_i, v_j). The planner snaps a UAV to its nearest grid vertex, not its cell centre: a
    2 km footprint on 500 m cells then covers a 4-cell (2 km) swath, as the real sensor does on
    average, where a cell-centred disc would claim 5 cells and make the planner space lanes
    one cell too far apart (the 1-cell slivers the first prototype left).
    """
    r = int(np.ceil(radius_m / cell_size_m)) + 1
    di, dj = np.mgrid[-r : r + 1, -r : r + 1]
    dn = (di + 0.5) * cell_size_m
    de = (dj + 0.5) * cell_size_m
    keep = dn**2 + de**2 <= radius_m**2 + 1e-9
    return np.stack([di[keep], dj[keep]], axis=-1).astype(np.int64)


def vertex_index(pos_ne_m: ArrayLike, cell_size_m: float) -> tuple[IntArray, IntArray]:
    """Nearest grid vertex (north, east indices) of points (any leading shape)."""
    p = np.asarray(pos_ne_m, dtype=float)
    vi = np.floor(p[..., 0] / cell_size_m + 0.5).astype(np.int64)
    vj = np.floor(p[..., 1] / cell_size_m + 0.5).astype(np.int64)
    return vi, vj


@dataclass(frozen=True)
class PaddedGrid:
    """The cell grid with a zero border of `pad` cells, addressed by flat padded indices.

    Lets the objective gather footprint cells with flat offsets and no bounds checks: any cell
    index is clamped into the border first, and the border holds zero value.
    """

    area: AreaConfig
    pad: int

    @property
    def rows(self) -> int:
        """Padded rows."""
        return self.area.cells_x + 2 * self.pad

    @property
    def cols(self) -> int:
        """Padded columns."""
        return self.area.cells_y + 2 * self.pad

    @property
    def size(self) -> int:
        """Padded cell count."""
        return self.rows * self.cols

    def index(self, ci: IntArray, cj: IntArray, reach: int) -> IntArray:
        """Flat padded index of (ci, cj) clamped to [-(reach + 1), cells + reach].

        A clamped point and every offset of at most `reach` from it stay outside the area
        (so they gather zeros) and inside the grid, provided pad >= 2 reach + 1.
        """
        i = np.minimum(np.maximum(ci, -reach - 1), self.area.cells_x + reach) + self.pad
        j = np.minimum(np.maximum(cj, -reach - 1), self.area.cells_y + reach) + self.pad
        return i * self.cols + j

    def embed(self, values: Array, fill: str = "zero") -> Array:
        """A flat (n_cells,) or (k, n_cells) array on the padded grid (zero or edge border)."""
        v = np.asarray(values, dtype=float)
        lead = v.shape[:-1]
        grid = v.reshape(*lead, self.area.cells_x, self.area.cells_y)
        widths = [(0, 0)] * len(lead) + [(self.pad, self.pad), (self.pad, self.pad)]
        if fill == "edge":
            return np.pad(grid, widths, mode="edge").reshape(*lead, -1)
        return np.pad(grid, widths, mode="constant").reshape(*lead, -1)


@dataclass(frozen=True)
class SwathStencil:
    """Footprint cells along a path without re-listing what the previous sample already saw.

    full: the vertex disc stencil (k, 2). delta[m]: the cells of the disc after a move m
    (m = 3 (di + 1) + (dj + 1), di, dj in {-1, 0, 1}) that the disc before it lacked, padded to a
    common width by repeating an entry (a duplicate changes no union); delta_len[m] says how
    many leading entries are new cells (0 for no move), for sums that must not see the padding.
    A path sampled at most one cell apart per axis then lists every cell of its footprints'
    union, with about half the entries of one full disc per sample.
    """

    full: IntArray
    delta: IntArray
    delta_len: IntArray
    reach: int

    @classmethod
    def build(cls, radius_m: float, cell_size_m: float) -> SwathStencil:
        """Stencils for a footprint of radius_m on cells of cell_size_m."""
        full = vertex_disc_stencil(radius_m, cell_size_m)
        base = {tuple(o) for o in full.tolist()}
        moves = []
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                # cells the disc gains by moving (di, dj), relative to the new vertex
                moved = {(a + di, b + dj) for a, b in base}
                new = sorted((a - di, b - dj) for a, b in moved - base)
                moves.append(new)
        width = max(len(m) for m in moves)
        delta = np.zeros((9, width, 2), dtype=np.int64)  # no move: (0, 0), seen already
        for k, m in enumerate(moves):
            if m:
                arr = np.asarray(m, dtype=np.int64)
                delta[k] = arr[np.arange(width) % len(arr)]
        reach = int(max(np.abs(full).max(), np.abs(delta).max()))
        delta_len = np.array([len(m) for m in moves], dtype=np.int64)
        return cls(full=full, delta=delta, delta_len=delta_len, reach=reach)

    def flat_offsets(self, cols: int) -> tuple[IntArray, IntArray]:
        """The stencils as flat offsets on a grid with `cols` columns: (k,) and (9, width)."""
        return (
            self.full[:, 0] * cols + self.full[:, 1],
            self.delta[..., 0] * cols + self.delta[..., 1],
        )

    def path_cells(
        self, samples_ne_m: Array, area: AreaConfig
    ) -> tuple[IntArray, NDArray[np.bool_]]:
        """Flat cells of the footprints along paths (..., M, 2) and which are in the area."""
        grid = PaddedGrid(area, 2 * self.reach + 1)
        flat_full, flat_delta = self.flat_offsets(grid.cols)
        ci, cj = vertex_index(samples_ne_m, area.cell_size_m)
        entries = swath_entries(grid.index(ci, cj, self.reach), ci, cj, flat_full, flat_delta)
        pi, pj = np.divmod(entries, grid.cols)
        i, j = pi - grid.pad, pj - grid.pad
        ok = (i >= 0) & (i < area.cells_x) & (j >= 0) & (j < area.cells_y)
        return np.where(ok, i * area.cells_y + j, 0), ok


def swath_entries(
    base: IntArray, ci: IntArray, cj: IntArray, flat_full: IntArray, flat_delta: IntArray
) -> IntArray:
    """Padded flat cells of a path's footprints: full disc at the first sample, then deltas.

    base, ci, cj: (..., M) padded flat index and raw vertex coordinates of each sample.
    Returns (..., k + (M - 1) * width).
    """
    move = 3 * (np.clip(np.diff(ci, axis=-1), -1, 1) + 1) + np.clip(np.diff(cj, axis=-1), -1, 1) + 1
    first = base[..., :1, None] + flat_full
    rest = base[..., 1:, None] + flat_delta[move]
    lead = base.shape[:-1]
    return np.concatenate([first.reshape(*lead, -1), rest.reshape(*lead, -1)], axis=-1)


def _segment_distance(points: Array, a: Array, b: Array) -> Array:
    """Distance from points (n, 2) to the segment a-b."""
    ab = b - a
    denom = float(np.dot(ab, ab))
    t = np.clip(((points - a) @ ab) / denom, 0.0, 1.0) if denom > 0 else np.zeros(len(points))
    closest = a + t[:, None] * ab
    return np.hypot(points[:, 0] - closest[:, 0], points[:, 1] - closest[:, 1])


def polygon_distance(points_ne_m: ArrayLike, polygon_ne_m: ArrayLike) -> Array:
    """Distance from each point to a polygon's boundary (0 on it), shape (n,)."""
    pts = np.asarray(points_ne_m, dtype=float).reshape(-1, 2)
    poly = np.asarray(polygon_ne_m, dtype=float)
    d = np.full(len(pts), np.inf)
    for k in range(len(poly)):
        d = np.minimum(d, _segment_distance(pts, poly[k], poly[(k + 1) % len(poly)]))
    return d


@dataclass(frozen=True)
class ForbiddenRaster:
    """Where a UAV must not be: forbidden zones grown by a margin, and outside the flight box.

    A boolean raster of resolution res_m over the area extended by boundary_margin_m on every
    side; any point outside the raster is forbidden. Built once per mission from prior
    information (threat zones are known to the control center, figure 6.16).
    """

    origin_ne_m: tuple[float, float]
    res_m: float
    blocked: NDArray[np.bool_]

    @classmethod
    def build(
        cls,
        area: AreaConfig,
        threats: list[ThreatZone],
        altitude_m: float,
        margin_m: float,
        boundary_margin_m: float,
        res_m: float = 100.0,
    ) -> ForbiddenRaster:
        """Rasterize the zones forbidden at altitude_m, each grown by margin_m."""
        size_n, size_e = area.size_ned_m
        n0, e0 = -boundary_margin_m, -boundary_margin_m
        rows = int(np.ceil((size_n + 2 * boundary_margin_m) / res_m))
        cols = int(np.ceil((size_e + 2 * boundary_margin_m) / res_m))
        nn = n0 + (np.arange(rows) + 0.5) * res_m
        ee = e0 + (np.arange(cols) + 0.5) * res_m
        grid = np.stack(np.meshgrid(nn, ee, indexing="ij"), axis=-1).reshape(-1, 2)
        blocked = np.zeros(len(grid), dtype=bool)
        # a raster cell is blocked when any point of it may be within margin of a zone
        grow = margin_m + res_m * np.sqrt(0.5)
        for zone in threats:
            if not zone.is_forbidden_at(altitude_m):
                continue
            poly = np.asarray(zone.polygon_ne_m, dtype=float)
            lo, hi = poly.min(axis=0) - grow, poly.max(axis=0) + grow
            near = np.all((grid >= lo) & (grid <= hi), axis=1)
            sub = grid[near]
            hit = zone.contains(sub) | (polygon_distance(sub, poly) <= grow)
            blocked[np.flatnonzero(near)[hit]] = True
        return cls(origin_ne_m=(n0, e0), res_m=res_m, blocked=blocked.reshape(rows, cols))

    @cached_property
    def padded_blocked(self) -> NDArray[np.bool_]:
        """The raster with a blocked one-cell border (clamped lookups land on "forbidden")."""
        return np.pad(self.blocked, 1, constant_values=True)

    def lookup(self, points_ne_m: ArrayLike) -> NDArray[np.bool_]:
        """True where a point is forbidden (any leading shape)."""
        p = np.asarray(points_ne_m, dtype=float)
        r = np.floor((p[..., 0] - self.origin_ne_m[0]) / self.res_m)
        c = np.floor((p[..., 1] - self.origin_ne_m[1]) / self.res_m)
        rows, cols = self.blocked.shape
        inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
        ri = np.where(inside, r, 0).astype(np.int64)
        ci = np.where(inside, c, 0).astype(np.int64)
        return ~inside | self.blocked[ri, ci]


def escape_circles(
    pos_ne_m: ArrayLike, heading_rad: ArrayLike, turn_radius_m: float, n: int = 12
) -> Array:
    """Points on the right then left minimum-radius loiter circles through a pose, (..., 2n, 2).

    If either circle is clear a fixed-wing UAV can always loiter there safely: scoring the
    final pose of a plan with them gives the receding horizon a safe terminal set. In the
    UAV's frame (forward, right) a right-turn circle point after turning theta is
    R (sin theta, 1 - cos theta); the left circle mirrors it.
    """
    pos = np.asarray(pos_ne_m, dtype=float)
    psi = np.asarray(heading_rad, dtype=float)
    theta = 2.0 * np.pi * np.arange(1, n + 1) / n
    fwd = turn_radius_m * np.sin(theta)
    side = turn_radius_m * (1.0 - np.cos(theta))
    a = np.concatenate([fwd, fwd])
    b = np.concatenate([side, -side])
    c, s_ = np.cos(psi)[..., None], np.sin(psi)[..., None]
    north = pos[..., 0:1] + a * c - b * s_
    east = pos[..., 1:2] + a * s_ + b * c
    return np.stack([north, east], axis=-1)

"""Parallel-sweep routes: lanes one footprint apart, Dubins-joined, one strip per UAV.

The lawnmower baseline flies these routes as they are; DE-RHC uses the same route as the
sweep reference it returns to between detours (guidance.py). Lanes run
north-south; the east extent is split into whole lanes, as evenly as possible among the UAVs
(25 lanes of 2 km over 50 km: 7, 6, 6, 6), so no strip ends in a partial, overlapping lane.
Lanes are joined by Dubins turns at R_min in the cheaper of boustrophedon and skip-one order
(at R = 2 km a 2 km lane offset needs a 12 km loop, a 4 km offset only a 6.3 km half circle).
"""

from __future__ import annotations

import math
from bisect import bisect_left
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from gcs.config.world import AreaConfig
from gcs.domain.angles import wrap_pi
from gcs.swarm.search.dubins import dubins_path
from gcs.swarm.search.geometry import vertex_disc_stencil, vertex_index
from gcs.swarm.search.tracking import project_route, rollout

Array = NDArray[np.float64]

ROUTE_SPACING_M = 100.0
_DONE_SPACING_M = 500.0


@dataclass(frozen=True)
class Route:
    """A densely sampled reference path: points (M, 2), headings (M,), arc length s (M,)."""

    points_ne_m: Array
    headings_rad: Array
    s_m: Array

    @property
    def length_m(self) -> float:
        """Total length."""
        return float(self.s_m[-1])

    def at(self, s: Array) -> tuple[Array, Array]:
        """Position and heading at arc lengths s (clamped to the route)."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length_m)
        k = np.clip(np.searchsorted(self.s_m, s) - 1, 0, len(self.s_m) - 2)
        seg = self.s_m[k + 1] - self.s_m[k]
        t = np.where(seg > 0, (s - self.s_m[k]) / np.where(seg > 0, seg, 1.0), 0.0)
        pos = self.points_ne_m[k] + t[..., None] * (self.points_ne_m[k + 1] - self.points_ne_m[k])
        dpsi = wrap_pi(self.headings_rad[k + 1] - self.headings_rad[k])
        return pos, self.headings_rad[k] + t * dpsi

    def project(self, pos_ne_m: Array, s_lo: float, s_hi: float) -> float:
        """Arc length of the route point nearest to pos within [s_lo, s_hi]."""
        lo = int(np.searchsorted(self.s_m, max(0.0, s_lo)))
        hi = int(np.searchsorted(self.s_m, min(self.length_m, s_hi), side="right"))
        if hi <= lo:
            return float(np.clip(s_lo, 0.0, self.length_m))
        d2 = np.sum((self.points_ne_m[lo:hi] - pos_ne_m) ** 2, axis=1)
        return float(self.s_m[lo + int(np.argmin(d2))])

    @cached_property
    def arrays(self) -> tuple[Array, Array, Array, Array]:
        """C-contiguous s, north, east, heading (the compiled rollout's view of the route)."""
        return (
            np.ascontiguousarray(self.s_m, dtype=float),
            np.ascontiguousarray(self.points_ne_m[:, 0], dtype=float),
            np.ascontiguousarray(self.points_ne_m[:, 1], dtype=float),
            np.ascontiguousarray(self.headings_rad, dtype=float),
        )

    @cached_property
    def _lists(self) -> tuple[list[float], list[float], list[float], list[float]]:
        """Python-float copies for the scalar paths (tracking_seed calls them per substep)."""
        pts = self.points_ne_m
        return self.s_m.tolist(), pts[:, 0].tolist(), pts[:, 1].tolist(), self.headings_rad.tolist()

    def at1(self, s: float) -> tuple[float, float, float]:
        """at() for one arc length in plain floats (same arithmetic, no array overhead)."""
        sm, pn, pe, hd = self._lists
        s = min(max(s, 0.0), sm[-1])
        k = min(max(bisect_left(sm, s) - 1, 0), len(sm) - 2)
        seg = sm[k + 1] - sm[k]
        t = (s - sm[k]) / seg if seg > 0 else 0.0
        dpsi = (hd[k + 1] - hd[k] + math.pi) % (2.0 * math.pi) - math.pi
        return pn[k] + t * (pn[k + 1] - pn[k]), pe[k] + t * (pe[k + 1] - pe[k]), hd[k] + t * dpsi

    def project1(self, n_m: float, e_m: float, s_lo: float, s_hi: float) -> float:
        """project() for one position in plain floats (compiled: tracking_seed calls it too)."""
        sm, pn, pe, _ = self.arrays
        return float(project_route(sm, pn, pe, float(n_m), float(e_m), float(s_lo), float(s_hi)))

    def tail(self, s_from: float) -> Route:
        """The route from arc length s_from on."""
        k = int(np.clip(np.searchsorted(self.s_m, s_from), 0, len(self.s_m) - 1))
        return Route(self.points_ne_m[k:], self.headings_rad[k:], self.s_m[k:] - self.s_m[k])

    def head(self, s_to: float) -> Route:
        """The route up to arc length s_to."""
        k = int(np.clip(np.searchsorted(self.s_m, s_to, side="right"), 2, len(self.s_m)))
        return Route(self.points_ne_m[:k], self.headings_rad[:k], self.s_m[:k])

    def reversed(self) -> Route:
        """The same path flown the other way."""
        return concat_route([(self.points_ne_m[::-1], self.headings_rad[::-1] + math.pi)])


def concat_route(parts: list[tuple[Array, Array]]) -> Route:
    """Join (points, headings) pieces into one Route (duplicate joints removed)."""
    pts = np.concatenate([p for p, _ in parts])
    hdg = np.concatenate([h for _, h in parts])
    step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-6])
    pts, hdg = pts[keep], hdg[keep]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return Route(pts, np.unwrap(hdg), s)


def join_route(pose: tuple[float, float, float], route: Route, turn_radius_m: float) -> Route:
    """A Dubins link from pose to the route's start, then the route."""
    start = (float(route.points_ne_m[0, 0]), float(route.points_ne_m[0, 1]))
    link = dubins_path(pose, (*start, float(route.headings_rad[0])), turn_radius_m)
    return concat_route([link.sample(ROUTE_SPACING_M), (route.points_ne_m, route.headings_rad)])


def lane_strips(
    area: AreaConfig, start_ne_m: Array, swath_m: float
) -> tuple[NDArray[np.int64], list[tuple[float, float]]]:
    """Split the east extent into whole lanes, evenly among the UAVs; assign strips to UAVs.

    Returns the owning UAV index of every cell (by its centre's east coordinate) and each UAV's
    (east_lo, east_hi) strip. Strips go to the UAVs nearest to them overall (Hungarian on the
    distance from the UAV to the strip's centre line).
    """
    n_uav = len(start_ne_m)
    size_n, size_e = area.size_ned_m
    lanes = max(n_uav, math.ceil(size_e / swath_m - 1e-9))
    counts = [lanes // n_uav + (1 if k < lanes % n_uav else 0) for k in range(n_uav)]
    edges = np.concatenate([[0.0], np.cumsum(counts) * swath_m])
    edges = np.minimum(edges, size_e)
    strips = [(float(edges[k]), float(edges[k + 1])) for k in range(n_uav)]
    centre_e = np.array([(a + b) / 2.0 for a, b in strips])
    cost = np.abs(start_ne_m[:, 1][:, None] - centre_e[None, :])
    cost = cost + 1e-6 * np.abs(start_ne_m[:, 0][:, None] - size_n / 2.0)
    uav_idx, strip_idx = linear_sum_assignment(cost)
    owner_of_strip = np.empty(n_uav, dtype=np.int64)
    owner_of_strip[strip_idx] = uav_idx
    east = area.cell_centers_ne_m()[:, 1]
    strip_of_cell = np.clip(np.searchsorted(edges, east, side="right") - 1, 0, n_uav - 1)
    per_uav = [strips[int(np.flatnonzero(owner_of_strip == i)[0])] for i in range(n_uav)]
    return owner_of_strip[strip_of_cell], per_uav


def strip_lanes(e_lo_m: float, e_hi_m: float, swath_m: float) -> Array:
    """East positions of the lanes of one strip (one swath apart, first half a swath in)."""
    k = max(1, math.ceil((e_hi_m - e_lo_m) / swath_m - 1e-9))
    lanes = e_lo_m + swath_m / 2.0 + swath_m * np.arange(k)
    return np.minimum(lanes, max(e_lo_m + swath_m / 2.0, e_hi_m - swath_m / 2.0))


def _lane_orders(k: int) -> list[list[int]]:
    boustro = list(range(k))
    skip = list(range(0, k, 2)) + list(range(k - 1 if k % 2 == 0 else k - 2, 0, -2))
    return [boustro, skip] if skip != boustro else [boustro]


def lawnmower_route(
    start_pose: tuple[float, float, float],
    lanes_e_m: Array,
    n_lo_m: float,
    n_hi_m: float,
    turn_radius_m: float,
    lane_mass: Array | None = None,
    lane_mass_north_m: Array | None = None,
    mass_weight: float = 0.5,
) -> Route:
    """The best candidate sweep over the lanes from the UAV's pose, Dubins-joined.

    Candidates: both lane orders (boustrophedon, skip-one), started from either side of the
    strip and either end of a lane; with prior mass per lane (lane_mass, at north positions
    lane_mass_north_m) also the same orders after first flying the lane(s) holding the most
    mass. Cost: route length + mass_weight * sum over lanes of mass x arc length at which the
    route reaches that mass (finding probable targets early is worth some extra flight).
    Lengths are compared in closed form and only the winner is sampled.
    """
    k = len(lanes_e_m)
    mass = np.zeros(k) if lane_mass is None else np.asarray(lane_mass, dtype=float)
    north = (
        np.full(k, 0.5 * (n_lo_m + n_hi_m))
        if lane_mass_north_m is None
        else np.asarray(lane_mass_north_m, dtype=float)
    )
    sequences: list[list[int]] = []
    for order in _lane_orders(k):
        sequences.append(order)
        sequences.append([k - 1 - o for o in order])
    for first in [int(x) for x in np.argsort(-mass)[:2] if mass[x] > 0.0]:
        rest = [x for x in range(k) if x != first]
        for order in _lane_orders(len(rest)):
            sequences.append([first] + [rest[o] for o in order])
            sequences.append([first] + [rest[len(rest) - 1 - o] for o in order])
    best: tuple[float, list[tuple[float, float, float, float]]] | None = None
    for seq in sequences:
        for north_first in (False, True):
            legs = []
            pose = start_pose
            going_north = north_first
            total = 0.0
            cost = 0.0
            for lane in seq:
                e = float(lanes_e_m[lane])
                a, b = (n_lo_m, n_hi_m) if going_north else (n_hi_m, n_lo_m)
                psi = 0.0 if going_north else math.pi
                total += dubins_path(pose, (a, e, psi), turn_radius_m).length_m
                cost += mass_weight * mass[lane] * (total + abs(north[lane] - a))
                total += abs(b - a)
                legs.append((a, b, e, psi))
                pose = (b, e, psi)
                going_north = not going_north
            cost += total
            if best is None or cost < best[0]:
                best = (cost, legs)
    assert best is not None
    parts: list[tuple[Array, Array]] = []
    pose = start_pose
    for a, b, e, psi in best[1]:
        parts.append(dubins_path(pose, (a, e, psi), turn_radius_m).sample(ROUTE_SPACING_M))
        n = max(2, math.ceil(abs(b - a) / ROUTE_SPACING_M) + 1)
        parts.append((np.stack([np.linspace(a, b, n), np.full(n, e)], -1), np.full(n, psi)))
        pose = (b, e, psi)
    return concat_route(parts)


def strip_route(
    area: AreaConfig,
    strip: tuple[float, float],
    pose: tuple[float, float, float],
    swath_m: float,
    turn_radius_m: float,
    prior_mass: Array | None = None,
    mass_weight: float = 0.5,
) -> Route:
    """The lawnmower route over one strip; lanes overrun the edges by a cell, turns lie outside.

    The overrun keeps the corner a tracker cuts into each turn outside the area. prior_mass
    (flat per-cell target probability, optional) lets lanes holding probable targets go first.
    """
    lanes = strip_lanes(strip[0], strip[1], swath_m)
    over = area.cell_size_m
    lane_mass = lane_north = None
    if prior_mass is not None:
        centers = area.cell_centers_ne_m()
        lane_of = np.argmin(np.abs(centers[:, 1][:, None] - lanes[None, :]), axis=1)
        inside = (centers[:, 1] >= strip[0]) & (centers[:, 1] < strip[1])
        m = np.where(inside, prior_mass, 0.0)
        lane_mass = np.bincount(lane_of, weights=m, minlength=len(lanes)).astype(float, copy=False)
        wn = np.bincount(lane_of, weights=m * centers[:, 0], minlength=len(lanes))
        lane_north = np.where(lane_mass > 0, wn / np.where(lane_mass > 0, lane_mass, 1), 0.0)
    return lawnmower_route(
        pose,
        lanes,
        -over,
        area.size_ned_m[0] + over,
        turn_radius_m,
        lane_mass,
        lane_north,
        mass_weight,
    )


def route_footprints(route: Route, area: AreaConfig, radius_m: float) -> tuple[Array, Array]:
    """Arc lengths every 500 m along a route and the cells (k, m) each one's footprint covers.

    Cells are flat indices, -1 outside the area (the planner's vertex-disc footprint).
    """
    s = np.arange(0.0, route.length_m + 1e-9, _DONE_SPACING_M)
    pos, _ = route.at(s)
    vi, vj = vertex_index(pos, area.cell_size_m)
    sten = vertex_disc_stencil(radius_m, area.cell_size_m)
    ci = vi[:, None] + sten[:, 0]
    cj = vj[:, None] + sten[:, 1]
    ok = (ci >= 0) & (ci < area.cells_x) & (cj >= 0) & (cj < area.cells_y)
    return s, np.where(ok, ci * area.cells_y + cj, -1)


def last_undone(s_samples: Array, cells: Array, done_cells: NDArray[np.bool_]) -> float | None:
    """Arc length of the last route sample that still sees an undone cell (None: all done)."""
    padded = np.concatenate([done_cells, [True]])
    idx = np.flatnonzero(~np.all(padded[cells], axis=1))
    return float(s_samples[idx[-1]]) if len(idx) else None


def next_undone(
    s_samples: Array, cells: Array, done_cells: NDArray[np.bool_], s_from: float
) -> float | None:
    """Arc length of the first route sample at or after s_from that still sees an undone cell."""
    start = int(np.searchsorted(s_samples, s_from - 1e-9))  # samples ascend: first s >= s_from
    padded = np.concatenate([done_cells, [True]])
    # the next undone sample is usually just ahead: scan in growing chunks
    chunk = 16
    while start < len(s_samples):
        idx = np.flatnonzero(~np.all(padded[cells[start : start + chunk]], axis=1))
        if len(idx):
            return float(s_samples[start + idx[0]])
        start += chunk
        chunk *= 4
    return None


def tracking_seed(
    route: Route,
    s0: float,
    pos_ne_m: Array,
    heading_rad: float,
    step_m: float,
    horizon: int,
    dpsi_max: float,
    substeps: int = 4,
    lookahead_m: float | None = None,
) -> tuple[Array, Array]:
    """Turns u (p,) that follow the route from the UAV's pose, and the points (p, 2) they reach.

    The turns come from pure pursuit of a carrot lookahead_m (default one step) ahead on the
    route, simulated in
    substeps over the horizon with the turn limit: on the route (lanes and R_min Dubins arcs
    alike) it reproduces the route, and off it (after a detour, or lagging a turn) it converges
    back smoothly with no steady lateral offset, which would leave a sliver along a whole lane.
    Each step's turn is the sum of its substeps' turns (one constant-curvature arc). The
    returned points are this rollout's track points, not route points: scoring a plan by its
    distance to route points would reward snapping onto the lane at once, and a receding horizon
    that flies only the first step of such plans overshoots and weaves.
    """
    look = step_m if lookahead_m is None else lookahead_m
    sm, pn, pe, hd = route.arrays
    return rollout(
        sm,
        pn,
        pe,
        hd,
        float(s0),
        float(pos_ne_m[0]),
        float(pos_ne_m[1]),
        float(heading_rad),
        float(step_m),
        int(horizon),
        float(dpsi_max),
        int(substeps),
        float(look),
    )

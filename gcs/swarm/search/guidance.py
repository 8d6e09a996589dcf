"""Where each UAV's DE-RHC horizon should lead: sweep its strip, pursue a prior, or tidy up.

This closes the two gaps the first prototype left: slivers (95% coverage
in 91 min against a lawnmower's 65 min) and no edge over a greedy planner on targets. A
10 km horizon sees neither the shape of the uncovered remainder nor a prior target 20 km away,
so each UAV gets one of three roles every decision (search.guidance = "sweep"):
- sweep: the UAV follows its strip's lawnmower route (sweep.py), whose lane order puts the
  lanes holding prior target mass first, from the first route point whose footprint is not yet
  fully observed, skipping (by a Dubins shortcut) what other UAVs or detours already covered.
  The DE objective gets the turns that follow the route (pure pursuit) as a seed and their
  track points as a soft reference (w_track); it keeps its own rewards, so it can still bend
  for a probable target near the lane.
- pursue: an unfound prior target is worth a trip and no route reaches it within pursue_eta_s.
  Value of target l to UAV i is max over 4 km blocks of (reward left in the block - beta *
  distance), beta = w1 / pursue_range_m; targets go to UAVs by a Hungarian assignment, one
  each, sticky; a UAV that has chased one target for pursue_max_s gives it up, and once all
  UAVs together have chased it for pursue_total_max_s nobody is sent after it again (a hard
  target is left to the sweeps rather than handed from UAV to UAV). The plan's end
  is scored by that value-to-go.
- free: the UAV's strip is done. If another UAV still has a long undone route, the free UAV
  takes the share of it that makes both finish together (when that saves minutes); otherwise
  it scores value-to-go over every uncovered cell no route will cover.
Cells the remaining routes will cover are "planned": they carry no coverage reward now (the
controller zeroes it), so a sweeping UAV is not tempted to shift its lane by a cell toward the
next lane (which would leave a sliver behind it), while orphans (zone shadows, missed edges)
stay worth a detour for anyone.
search.guidance = "value" uses only the value-to-go (own strip for coverage, nearest UAV for
targets), and "none" neither: the chapter's plain RHC (planner de-rhc).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from gcs.config.search import SearchConfig
from gcs.config.world import AreaConfig
from gcs.swarm.search.dubins import dubins_path
from gcs.swarm.search.map import SearchMap
from gcs.swarm.search.sweep import (
    Route,
    join_route,
    last_undone,
    next_undone,
    route_footprints,
    strip_route,
    tracking_seed,
)
from gcs.swarm.search.value import BlockGrid, assign_target_claims

Array = NDArray[np.float64]

_STICKY_BONUS = 0.05
_STEAL_MIN_M = 20000.0


@dataclass
class _Uav:
    """Per-UAV guidance state."""

    route: Route | None = None
    route_s: Array | None = None
    route_cells: Array | None = None
    route_pts: Array | None = None
    cursor_m: float = 0.0
    mode: str = "sweep"
    target: int | None = None
    chase_s: dict[int, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Guidance:
    """What the guidance adds to one decision's SearchProblem."""

    terminal: Array
    ref_ne_m: Array
    ref_weight: Array
    seeds: Array
    modes: tuple[str, ...]
    planned: NDArray[np.bool_] | None = None


class SearchGuidance:
    """Roles, sweep routes and value-to-go for a fleet (state persists across decisions)."""

    def __init__(
        self,
        cfg: SearchConfig,
        area: AreaConfig,
        strips: list[tuple[float, float]],
        partition: NDArray[np.int64],
        searchable: NDArray[np.bool_],
        footprint_diameter_m: float,
        turn_radius_m: float,
    ) -> None:
        self.cfg = cfg
        self.area = area
        self.strips = strips
        self.partition = partition
        self.searchable = searchable
        self.diameter_m = footprint_diameter_m
        self.turn_radius_m = turn_radius_m
        self.blocks = BlockGrid.build(area)
        self.mode = cfg.options().guidance
        self.uavs = [_Uav() for _ in strips]
        self._last_s: float | None = None
        self._chase_total_s: dict[int, float] = {}

    # -- routes ---------------------------------------------------------------------------
    def _set_route(self, u: _Uav, route: Route) -> None:
        u.route = route
        u.route_s, u.route_cells = route_footprints(route, self.area, 0.5 * self.diameter_m)
        u.route_pts = route.at(u.route_s)[0]
        u.cursor_m = 0.0

    def _sweep_refs(
        self,
        u: _Uav,
        pose: tuple[float, float, float],
        done: NDArray[np.bool_],
        step_m: float,
        dpsi_max: float,
        rejoin: bool,
    ) -> tuple[Array, Array] | None:
        """Reference points and seed along the route, or None when the route is finished."""
        assert u.route is not None and u.route_s is not None and u.route_cells is not None
        pos = np.array(pose[:2])
        s = u.route.project1(pose[0], pose[1], u.cursor_m - step_m, u.cursor_m + 3.0 * step_m)
        s_next = next_undone(u.route_s, u.route_cells, done, s)
        if s_next is None:
            return None
        goal_pose = u.route.at1(s_next)
        ahead = s_next - s
        if rejoin or ahead > 2.0 * step_m:
            shortcut = dubins_path(pose, goal_pose, self.turn_radius_m).length_m
            on_n, on_e, _ = u.route.at1(s)
            off_route = math.hypot(on_n - pose[0], on_e - pose[1])
            if rejoin or off_route > step_m or shortcut + 2.0 * step_m < ahead:
                self._set_route(u, join_route(pose, u.route.tail(s_next), self.turn_radius_m))
                s = 0.0
        u.cursor_m = s
        return tracking_seed(u.route, s, pos, pose[2], step_m, self.cfg.horizon_points, dpsi_max)

    def _steal(self, thief: int, pose: tuple[float, float, float], done: NDArray[np.bool_]) -> bool:
        """Give the free UAV `thief` the far part of another UAV's undone route, if it pays.

        With rem metres left for the donor and a trip of d to the hand-over point, a share
        f = (rem - d) / (2 rem) makes both finish together, (rem - d) / 2 sooner than the donor
        alone; the best donor must save at least steal_min_m / 4 (a few minutes).
        """
        best, best_gain = None, 0.25 * _STEAL_MIN_M
        here = np.array(pose[:2])
        for j, v in enumerate(self.uavs):
            if j == thief or v.route is None or v.route_s is None or v.route_cells is None:
                continue
            last = last_undone(v.route_s, v.route_cells, done)
            if last is None or last - v.cursor_m < _STEAL_MIN_M:
                continue
            rem = last - v.cursor_m
            # the trip to a point about half-way along (refined once with its own distance)
            mid = v.cursor_m + 0.5 * rem
            trip = float(np.linalg.norm(v.route.at(np.array([mid]))[0][0] - here))
            share = (rem - trip) / (2.0 * rem)
            if share <= 0.05:
                continue
            split = v.cursor_m + (1.0 - share) * rem
            gain = 0.5 * (rem - trip)
            if gain > best_gain:
                best, best_gain = (j, split), gain
        if best is None:
            return False
        donor = self.uavs[best[0]]
        assert donor.route is not None
        tail = donor.route.tail(best[1])
        cursor = donor.cursor_m
        self._set_route(donor, donor.route.head(best[1]))
        donor.cursor_m = cursor
        self._set_route(self.uavs[thief], join_route(pose, tail, self.turn_radius_m))
        return True

    # -- pursuit --------------------------------------------------------------------------
    def _route_etas_s(self, points_ne_m: Array, speed_m_s: float) -> Array:
        """How soon some UAV's remaining route passes over each point (inf: never), (T,)."""
        best = np.full(len(points_ne_m), np.inf)
        reach2 = (0.5 * self.diameter_m + self.area.cell_size_m) ** 2
        for u in self.uavs:
            if u.route_pts is None or u.route_s is None:
                continue
            ahead = u.route_s >= u.cursor_m
            if not ahead.any():
                continue
            d2 = np.sum((u.route_pts[ahead][:, None, :] - points_ne_m[None]) ** 2, axis=-1)
            hit = d2 <= reach2
            first = np.argmax(hit, axis=0)  # the first sample over each point, if any
            eta = (u.route_s[ahead][first] - u.cursor_m) / speed_m_s
            best = np.where(hit.any(axis=0), np.minimum(best, eta), best)
        return best

    def _assign(self, smap: SearchMap, pos: Array, dt_s: float, speed_m_s: float) -> None:
        """Give unfound prior targets to the UAVs for which they are worth the trip.

        A target some sweep route reaches within pursue_eta_s is left to that sweep (the
        routes already fly lanes with prior mass first), unless it is being chased already.
        """
        cfg = self.cfg
        live = [k for k, tb in enumerate(smap.targets) if not tb.resolved]
        for u in self.uavs:
            if u.target is not None:
                u.chase_s[u.target] = u.chase_s.get(u.target, 0.0) + dt_s
                self._chase_total_s[u.target] = self._chase_total_s.get(u.target, 0.0) + dt_s
        if not live:
            for u in self.uavs:
                u.target = None
            return
        beta = cfg.w1 / cfg.pursue_range_m
        d = np.linalg.norm(pos[:, None, :] - self.blocks.centers_ne_m[None], axis=-1)
        value = np.full((len(self.uavs), len(live)), -np.inf)
        for c, k in enumerate(live):
            r = self._pursuit_value(smap, k)
            value[:, c] = np.max(r[None, :] - beta * d, axis=1)
        chased = {u.target for u in self.uavs}
        cols = [c for c, k in enumerate(live) if k not in chased]
        cols = [c for c in cols if smap.targets[live[c]].mass_in_area() > 0.0]
        if cols:
            centroids = np.stack(
                [
                    np.average(tb.pos_ne_m, axis=0, weights=tb.weight + 1e-300)
                    for tb in (smap.targets[live[c]] for c in cols)
                ]
            )
            reached = self._route_etas_s(centroids, speed_m_s) <= cfg.pursue_eta_s
            for c in np.asarray(cols)[reached]:
                value[:, c] = -np.inf
        for i, u in enumerate(self.uavs):
            for c, k in enumerate(live):
                spent = self._chase_total_s.get(k, 0.0) > cfg.pursue_total_max_s
                if spent or u.chase_s.get(k, 0.0) > cfg.pursue_max_s:
                    value[i, c] = -np.inf
                elif u.target == k:
                    value[i, c] += _STICKY_BONUS
        ok = value > cfg.pursue_min_value
        cost = np.where(ok, -value, 1e9)
        rows, cols = linear_sum_assignment(cost)
        for u in self.uavs:
            u.target = None
        for i, c in zip(rows, cols, strict=True):
            if ok[i, c]:
                self.uavs[i].target = live[c]

    def _pursuit_value(self, smap: SearchMap, k: int) -> Array:
        """Block sums of what finding prior target k is worth (expected detections)."""
        cfg = self.cfg
        q = smap.targets[k].cell_mass(self.area.n_cells)
        r = self.blocks.block_sums(cfg.w1 * smap.p_detect * q + cfg.w2 * (1 - smap.chi) * q)
        return r

    # -- one decision ---------------------------------------------------------------------
    def update(
        self,
        now_s: float,
        smap: SearchMap,
        pos: Array,
        heading: Array,
        step_m: Array,
        cov_value: Array,
    ) -> Guidance:
        """Roles, references, seeds and terminal values for this decision."""
        cfg = self.cfg
        n, p = len(pos), cfg.horizon_points
        dt = 0.0 if self._last_s is None else now_s - self._last_s
        self._last_s = now_s
        terminal = np.zeros((n, self.area.n_cells))
        refs = np.zeros((n, p, 2))
        ref_w = np.zeros(n)
        seeds = np.zeros((n, p))
        modes: list[str] = []
        if self.mode == "none":
            return Guidance(terminal, refs, ref_w, seeds, tuple("plain" for _ in range(n)))
        beta_cov = cfg.w_cov * self.diameter_m / self.area.cell_size_m**2
        if self.mode == "value":
            terminal = self._value_only(smap, pos, cov_value, beta_cov)
            return Guidance(terminal, refs, ref_w, seeds, tuple("value" for _ in range(n)))
        done = smap.observed | ~self.searchable
        for i, u in enumerate(self.uavs):
            if u.route is None:
                pose = (float(pos[i, 0]), float(pos[i, 1]), float(heading[i]))
                mass = smap.prior_mass()
                self._set_route(
                    u,
                    strip_route(
                        self.area,
                        self.strips[i],
                        pose,
                        self.diameter_m,
                        self.turn_radius_m,
                        mass,
                        cfg.lane_mass_weight,
                    ),
                )
        self._assign(smap, pos, dt, float(np.mean(step_m)) / cfg.step_s)
        for i, u in enumerate(self.uavs):
            pose = (float(pos[i, 0]), float(pos[i, 1]), float(heading[i]))
            dmax = float(step_m[i]) / self.turn_radius_m
            if u.route is None:
                strip = self.strips[i]
                mass = smap.prior_mass()
                self._set_route(
                    u,
                    strip_route(self.area, strip, pose, self.diameter_m, self.turn_radius_m, mass),
                )
            was = u.mode
            if u.target is not None:
                u.mode = "pursue"
                r = self._pursuit_value(smap, u.target)
                beta = cfg.w1 / cfg.pursue_range_m
                terminal[i] = cfg.w_term * self.blocks.value_to_go(r[None, :], beta)[0]
                modes.append(u.mode)
                continue
            sweep = self._sweep_refs(u, pose, done, float(step_m[i]), dmax, rejoin=was != "sweep")
            if sweep is not None:
                u.mode = "sweep"
                refs[i], seeds[i] = sweep
                ref_w[i] = 1.0
            else:
                u.mode = "free"
                if self._steal(i, pose, done):
                    sweep = self._sweep_refs(u, pose, done, float(step_m[i]), dmax, rejoin=False)
                    if sweep is not None:
                        u.mode = "sweep"
                        refs[i], seeds[i] = sweep
                        ref_w[i] = 1.0
            modes.append(u.mode)
        planned = np.zeros(self.area.n_cells + 1, dtype=bool)
        for u in self.uavs:
            if u.route_s is not None and u.route_cells is not None:
                ahead = u.route_cells[u.route_s >= u.cursor_m]
                planned[ahead.reshape(-1)] = True
        planned = planned[:-1]
        for i, u in enumerate(self.uavs):
            if u.mode == "free":
                todo = cov_value * (~done & ~planned)
                terminal[i] = (
                    cfg.w_term
                    * self.blocks.value_to_go(self.blocks.block_sums(todo)[None, :], beta_cov)[0]
                )
        return Guidance(terminal, refs, ref_w, seeds, tuple(modes), planned)

    def _value_only(self, smap: SearchMap, pos: Array, cov_value: Array, beta_cov: float) -> Array:
        """guidance = "value": own-strip coverage plus nearest-UAV target value-to-go."""
        cfg = self.cfg
        n = len(pos)
        rho = smap.unfound_probability()
        target_part = cfg.w1 * smap.p_detect * rho + cfg.w2 * (1.0 - smap.chi) * rho
        r_cov = np.stack(
            [self.blocks.block_sums(cov_value * (self.partition == i)) for i in range(n)]
        )
        claim = assign_target_claims(pos, self.blocks.centers_ne_m)
        r_tgt = self.blocks.block_sums(target_part)
        reward = r_cov + r_tgt[None, :] * (claim[None, :] == np.arange(n)[:, None])
        return cfg.w_term * self.blocks.value_to_go(reward, beta_cov)

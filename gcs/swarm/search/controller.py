"""The cooperative search mission's decision logic, with no I/O (used by both engines).

The control center feeds it what arrives over MAVLink (or, in the direct engine, what the
simulated sensor returns): `ingest` one observation at a time, `decide` every decision period
with the UAVs' current poses. It never sees ground truth: targets are known only through
observations and the scenario's prior information (threat zones, search.prior).

Per decision: the map is aged to now, the hormone field dissipates, the cell values, hormone and
value-to-go become a SearchProblem, and the configured planner (de-rhc, de-guided, lawnmower,
greedy or random, with the options of search.options()) turns it into one TrackPlan per UAV.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.search import SearchConfig
from gcs.config.vehicles import G_M_S2, UavFleetConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.optim.de_blocks import warm_up as warm_up_de
from gcs.swarm.search.baselines import GreedyPlanner, LawnmowerPlanner, RandomPlanner
from gcs.swarm.search.de_rhc import DeRhcPlanner, PlanResult
from gcs.swarm.search.geometry import ForbiddenRaster, SwathStencil, arc_track, escape_circles
from gcs.swarm.search.guidance import SearchGuidance
from gcs.swarm.search.hormones import HormoneField
from gcs.swarm.search.map import Detection, SearchMap
from gcs.swarm.search.objective import ObjectiveWeights, SearchProblem
from gcs.swarm.search.objective_compiled import warm_up as warm_up_objective
from gcs.swarm.search.sweep import lane_strips
from gcs.swarm.search.track_plan import TrackPlan
from gcs.swarm.search.tracking import warm_up as warm_up_tracking
from gcs.swarm.search.value import coverage_value

Array = NDArray[np.float64]


@dataclass(frozen=True)
class UavSearchState:
    """What the control center knows of one UAV at decision time (from its telemetry)."""

    pos_ne_m: tuple[float, float]
    heading_rad: float
    speed_m_s: float | None = None


def search_speed_m_s(cfg: SearchConfig, uav: UavFleetConfig) -> float:
    """Cruise speed for search: search.cruise_speed_m_s, else the airframe's v_max (6.35)."""
    return cfg.cruise_speed_m_s if cfg.cruise_speed_m_s is not None else uav.airframe.v_max_m_s


def search_turn_radius_m(cfg: SearchConfig, uav: UavFleetConfig) -> float:
    """R_min at search speed: turn_radius_min_m, never tighter than the bank/load/rate limits."""
    af = uav.airframe
    v = search_speed_m_s(cfg, uav)
    tan_lim = min(math.tan(math.radians(af.bank_max_deg)), math.sqrt(af.load_factor_max**2 - 1))
    r_phys = v * v / (G_M_S2 * tan_lim)
    r_rate = v / af.chi_rate_max_rad_s
    r = max(r_phys, r_rate)
    return max(r, af.turn_radius_min_m) if af.turn_radius_min_m is not None else r


def searchable_cells(
    area: AreaConfig, threats: list[ThreatZone], altitude_m: float
) -> NDArray[np.bool_]:
    """Cells whose centre is outside every zone forbidden at the search altitude."""
    centers = area.cell_centers_ne_m()
    ok = np.ones(area.n_cells, dtype=bool)
    for zone in threats:
        if zone.is_forbidden_at(altitude_m):
            ok &= ~zone.contains(centers)
    return ok


class SearchController:
    """Extended search map + planner for one mission (state lives here; no I/O, no truth)."""

    def __init__(
        self,
        search_cfg: SearchConfig,
        area: AreaConfig,
        threats: list[ThreatZone],
        sensor: SensorConfig,
        uav: UavFleetConfig,
        seed: int,
    ) -> None:
        self.cfg = search_cfg
        self.options = search_cfg.options()
        self.area = area
        self.threats = list(threats)
        self.sensor = sensor
        self.uav_cfg = uav
        seq = np.random.SeedSequence(seed)
        map_seed, plan_seed = seq.spawn(2)
        self.map = SearchMap(
            search_cfg, area, self.threats, sensor, np.random.default_rng(map_seed)
        )
        self._plan_rng = np.random.default_rng(plan_seed)
        self.hormone = HormoneField(search_cfg.hormone, area, search_cfg.decision_period_s)
        self.speed_m_s = search_speed_m_s(search_cfg, uav)
        self.turn_radius_m = search_turn_radius_m(search_cfg, uav)
        base_alt = search_cfg.altitude_m or uav.airframe.cruise_alt_m
        top = base_alt + max(uav.count - 1, 0) * search_cfg.altitude_layer_m
        if top > uav.airframe.max_alt_m:
            raise ValueError(
                f"search.altitude_m: the highest search layer ({top} m) is above "
                f"uav.airframe.max_alt_m ({uav.airframe.max_alt_m} m)"
            )
        self.base_altitude_m = base_alt
        self.raster = ForbiddenRaster.build(
            area,
            self.threats,
            base_alt,
            search_cfg.forbidden_margin_m,
            search_cfg.boundary_margin_m,
        )
        self.searchable = searchable_cells(area, self.threats, base_alt)
        self.searchable &= ~self.map.ground_blocked
        self.swath = SwathStencil.build(sensor.radius_m, area.cell_size_m)
        self.weights = ObjectiveWeights(
            w_track=search_cfg.w_track,
            w3=search_cfg.w3,
            w4=search_cfg.w4,
            alpha_c=search_cfg.alpha_c,
            r0=search_cfg.r0,
            turn_cost_s_per_rad=search_cfg.turn_cost_s_per_rad,
            footprint_diameter_m=sensor.footprint_diameter_m,
            footprint_union=self.options.footprint == "union",
        )
        self._planner: DeRhcPlanner | GreedyPlanner | RandomPlanner | LawnmowerPlanner | None
        self._planner = None
        self._ids: tuple[int, ...] = ()
        self._partition: NDArray[np.int64] | None = None
        self._strips: list[tuple[float, float]] = []
        self._guidance: SearchGuidance | None = None
        self.modes: dict[int, str] = {}
        self._u_prev: dict[int, Array] = {}
        self._plans: dict[int, TrackPlan] = {}
        self._tracks: dict[int, list[tuple[float, float, float]]] = {}
        self._last_deposit_s: dict[int, float] = {}
        self._last_decision_s: float | None = None
        self.decision_ms: list[float] = []
        self.rejected = 0
        # compile (or load from numba's cache) the kernels now, not in the first decision
        warm_up_tracking()
        if search_cfg.uses_de_planner:
            warm_up_de()
        if search_cfg.objective_backend == "compiled":
            warm_up_objective()

    # -- inputs ---------------------------------------------------------------------------
    def ingest(
        self,
        uav_id: int,
        t_s: float,
        pos_ne_m: ArrayLike,
        cells: ArrayLike,
        detected: ArrayLike,
    ) -> list[Detection]:
        """One observation (a SWARM_SEARCH_OBS, reassembled). Returns detections it caused.

        Raises ValueError (naming the field) for malformed input and counts it in `rejected`;
        the map is left unchanged in that case.
        """
        try:
            pos = np.asarray(pos_ne_m, dtype=float).reshape(-1)[:2]
            if pos.size != 2 or not np.all(np.isfinite(pos)):
                raise ValueError(f"pos_ne_m: expected 2 finite numbers, got {pos_ne_m!r}")
            if not math.isfinite(float(t_s)):
                raise ValueError(f"t_s: not finite ({t_s!r})")
            found = self.map.ingest(float(t_s), cells, detected)
        except (ValueError, TypeError) as exc:
            self.rejected += 1
            raise ValueError(str(exc)) from None
        self._tracks.setdefault(uav_id, []).append((float(t_s), float(pos[0]), float(pos[1])))
        last = self._last_deposit_s.get(uav_id)
        period = self.cfg.hormone.deposit_period_s
        if last is None or t_s - last >= period:
            gap = period if last is None else min(float(t_s) - last, 4.0 * period)
            self.hormone.deposit(pos, strength=gap / self.cfg.decision_period_s)
            self._last_deposit_s[uav_id] = float(t_s)
        return found

    # -- decisions ------------------------------------------------------------------------
    def altitude_for(self, uav_id: int) -> float:
        """Search altitude of a UAV: one layer per UAV (index in id order) above the base."""
        idx = self._ids.index(uav_id) if uav_id in self._ids else 0
        return self.base_altitude_m + idx * self.cfg.altitude_layer_m

    def _make_planner(self) -> None:
        kind = self.cfg.planner
        if self.cfg.uses_de_planner:
            self._planner = DeRhcPlanner(self.cfg.de, self._plan_rng, self.options.optimizer)
        elif kind == "greedy":
            self._planner = GreedyPlanner()
        elif kind == "random":
            self._planner = RandomPlanner(self._plan_rng)
        else:
            self._planner = LawnmowerPlanner(
                self.area, self._strips, self.sensor.footprint_diameter_m
            )

    def _problem(
        self, now_s: float, pos: Array, heading: Array, speed: Array
    ) -> tuple[SearchProblem, Array | None]:
        """This decision's SearchProblem (and DE seeds from the guidance, if any)."""
        cfg, opts = self.cfg, self.options
        m = self.map
        rho = m.unfound_probability()
        # JT (6.43, w1: p, or Pd * p) and JF (6.44, w2), over cells with no found target
        jt = cfg.w1 * m.p_detect * rho if opts.target_reward == "pd_p" else cfg.w1 * rho
        target_part = jt + cfg.w2 * (1.0 - m.chi) * rho
        if opts.coverage_reward:
            cov = cfg.w_cov * coverage_value(m.observed, self.searchable, self.area, cfg.w_edge)
        else:
            cov = np.zeros(self.area.n_cells)
        n = len(pos)
        step_s = cfg.step_s
        step_m = speed * step_s
        terminal = np.zeros((n, self.area.n_cells))
        refs = ref_w = seeds = None
        if cfg.uses_de_planner:
            assert self._guidance is not None
            g = self._guidance.update(now_s, m, pos, heading, step_m, cov)
            terminal, refs, ref_w, seeds = g.terminal, g.ref_ne_m, g.ref_weight, g.seeds
            self.modes = dict(zip(self._ids, g.modes, strict=True))
            if g.planned is not None:
                cov = np.where(g.planned, 0.0, cov)
        problem = SearchProblem(
            area=self.area,
            cell_value=target_part + cov,
            hormone=self.hormone.flat().copy() if opts.hormones else np.zeros(self.area.n_cells),
            terminal=terminal,
            raster=self.raster,
            swath=self.swath,
            pos_ne_m=pos,
            heading_rad=heading,
            speed_m_s=speed,
            step_m=step_m,
            turn_radius_m=self.turn_radius_m,
            horizon=cfg.horizon_points,
            samples_per_step=max(
                cfg.samples_per_step,
                math.ceil(float(np.max(step_m)) / self.area.cell_size_m - 1e-9),
            ),
            weights=self.weights,
            ref_ne_m=refs,
            ref_weight=ref_w,
            backend=cfg.objective_backend,
        )
        return problem, seeds

    def decide(
        self, now_s: float, uav_states: Mapping[int, UavSearchState]
    ) -> dict[int, TrackPlan]:
        """Plan the next track points of every UAV in uav_states (keyed by UAV id)."""
        if not uav_states:
            return {}
        t0 = time.perf_counter()
        ids = tuple(sorted(uav_states))
        pos = np.array([uav_states[i].pos_ne_m for i in ids], dtype=float)
        if not np.all(np.isfinite(pos)):
            raise ValueError(f"uav_states: non-finite position in {pos.tolist()}")
        heading = np.array([uav_states[i].heading_rad for i in ids], dtype=float)
        speed = np.full(len(ids), self.speed_m_s)
        if ids != self._ids or self._partition is None:
            self._ids = ids
            self._partition, self._strips = lane_strips(
                self.area, pos, self.sensor.footprint_diameter_m
            )
            self._guidance = SearchGuidance(
                self.cfg,
                self.area,
                self._strips,
                self._partition,
                self.searchable,
                self.sensor.footprint_diameter_m,
                self.turn_radius_m,
            )
            self._u_prev = {}
            self._make_planner()
        if self._last_decision_s is not None:
            self.hormone.dissipate(now_s - self._last_decision_s)
        self._last_decision_s = now_s
        self.map.advance(now_s)
        problem, seeds = self._problem(now_s, pos, heading, speed)
        u_prev = None
        if all(i in self._u_prev for i in ids):
            u_prev = np.stack([self._u_prev[i] for i in ids])
        assert self._planner is not None
        if isinstance(self._planner, DeRhcPlanner):
            result: PlanResult = self._planner.plan(problem, u_prev, seeds)
        else:
            result = self._planner.plan(problem, u_prev)
        plans = self._to_plans(now_s, ids, problem, result)
        self.decision_ms.append(1e3 * (time.perf_counter() - t0))
        return plans

    def _to_plans(
        self, now_s: float, ids: tuple[int, ...], problem: SearchProblem, result: PlanResult
    ) -> dict[int, TrackPlan]:
        u = np.clip(result.u, -1.0, 1.0)
        dpsi = u * problem.dpsi_max_rad[:, None]
        tr = arc_track(problem.pos_ne_m, problem.heading_rad, dpsi, problem.step_m)
        circles = self.raster.lookup(
            escape_circles(tr.points_ne_m[:, -1], tr.headings_rad[:, -1], self.turn_radius_m)
        )
        half = circles.shape[-1] // 2
        plans: dict[int, TrackPlan] = {}
        for k, uid in enumerate(ids):
            right_clear = not circles[k, :half].any()
            plan = TrackPlan(
                uav_id=uid,
                issued_s=float(now_s),
                start_ne_m=(float(problem.pos_ne_m[k, 0]), float(problem.pos_ne_m[k, 1])),
                start_heading_rad=float(problem.heading_rad[k]),
                dpsi_rad=tuple(float(x) for x in dpsi[k]),
                step_m=float(problem.step_m[k]),
                speed_m_s=float(problem.speed_m_s[k]),
                altitude_m=self.altitude_for(uid),
                turn_radius_m=self.turn_radius_m,
                loiter_side=1.0 if right_clear else -1.0,
            )
            plans[uid] = plan
            self._plans[uid] = plan
            self._u_prev[uid] = u[k]
        return plans

    # -- accessors ------------------------------------------------------------------------
    def probability(self) -> Array:
        """p of 6.38 as a (cells_x, cells_y) array."""
        return self.map.grid(self.map.probability_flat())

    def certainty(self) -> Array:
        """chi of 6.38 as a (cells_x, cells_y) array."""
        return self.map.grid(self.map.chi.copy())

    def hormone_map(self) -> Array:
        """H of 6.38 as a (cells_x, cells_y) array."""
        return self.hormone.field.copy()

    def observed(self) -> Array:
        """Which cells have been observed at least once, (cells_x, cells_y) booleans."""
        return self.map.grid(self.map.observed.copy())

    def coverage_fraction(self) -> float:
        """Fraction of the searchable cells observed at least once."""
        return float(np.count_nonzero(self.map.observed & self.searchable)) / max(
            1, int(np.count_nonzero(self.searchable))
        )

    def entropy_bits(self) -> float:
        """Total map entropy."""
        return self.map.entropy_bits()

    def detections(self) -> list[Detection]:
        """Cells the map believes hold targets, with first/last detection times."""
        return self.map.detections()

    def plans(self) -> dict[int, TrackPlan]:
        """The newest plan of every UAV."""
        return dict(self._plans)

    def tracks(self) -> dict[int, Array]:
        """Observed positions per UAV: (k, 3) arrays of (t_s, north_m, east_m)."""
        return {k: np.asarray(v, dtype=float) for k, v in self._tracks.items()}

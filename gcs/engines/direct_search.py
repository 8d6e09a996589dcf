"""The `direct` engine for the search mission (6.3): one process, lockstep, deterministic.

The same SearchController the MAVLink planner loop uses decides every decision period from the
UAVs' poses; the UAVs fly its TrackPlans with the simulator's own 3-DOF model and velocity-vector
autopilot (vehicles_sim.dynamics / autopilot, honouring turn_radius_min_m), steered along each
plan by the same `track_velocity_command` a MAVLink setpoint stream would carry. Each UAV's
sensor looks at `world.sensor.rate_hz`; every look goes to the controller exactly as a
SWARM_SEARCH_OBS would (cells + reports, no truth). Metrics are scored against the world's
truth on the side, and the UAVs' separation (aviation's horizontal AND vertical minimums) by
the one monitor (gcs/swarm/safety.py) at every physics step.

flight="kinematic" instead moves each UAV exactly along its plan's arcs (6.35 with the turn
limit), which isolates planning from tracking in tests and comparisons.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from gcs.config.scenario import Scenario
from gcs.engines.direct_flocking import initial_states
from gcs.engines.results import write_results
from gcs.engines.search_snapshots import MapSnapshots
from gcs.swarm.safety import SeparationMonitor
from gcs.swarm.search.controller import SearchController, UavSearchState
from gcs.swarm.search.metrics import SearchMetrics
from gcs.swarm.search.track_plan import TrackPlan, track_velocity_command
from vehicles_sim.autopilot.guidance import climb_gamma
from vehicles_sim.autopilot.velocity_vector import velocity_vector_control
from vehicles_sim.dynamics.uav import CHI, DOWN, EAST, NORTH, UavParams, V, step_uav
from vehicles_sim.world import World

Array = NDArray[np.float64]

SAMPLE_PERIOD_S = 10.0


@dataclass(frozen=True)
class SearchRun:
    """A direct run's results.json summary, time series and a few diagnostics."""

    scenario: Scenario
    seed: int
    summary: dict[str, Any]
    series: dict[str, Any]
    extra: dict[str, Any] = field(default_factory=dict)
    controller: SearchController | None = field(default=None, repr=False, compare=False)
    world: World | None = field(default=None, repr=False, compare=False)

    def write(self, out_dir: str | Path) -> Path:
        """Write DIR/results.json."""
        return write_results(
            out_dir, self.scenario.name, self.seed, "direct", self.summary, self.series, self.extra
        )


def _kinematic_state(plans: dict[int, TrackPlan], ids: list[int], t_s: float) -> Array:
    out = np.zeros((len(ids), 6))
    for k, uid in enumerate(ids):
        pos, psi = plans[uid].pose_at(t_s)
        out[k, V] = plans[uid].speed_m_s
        out[k, CHI] = math.remainder(psi, 2.0 * math.pi)
        out[k, NORTH], out[k, EAST] = pos
        out[k, DOWN] = -plans[uid].altitude_m
    return out


def run_direct_search(
    scenario: Scenario,
    seed: int | None = None,
    duration_s: float | None = None,
    physics_hz: float = 2.0,
    flight: Literal["3dof", "kinematic"] = "3dof",
    snapshots_s: Sequence[float] = (),
) -> SearchRun:
    """Fly the search mission in lockstep and score it (deterministic for a seed).

    snapshots_s: mission times at which the control center's maps (p, chi, hormone) are
    copied into series["map_snapshots"] (figure 6.16), at the first sample at or after each.
    """
    if scenario.search is None or scenario.world is None:
        raise ValueError(f"scenario {scenario.name!r} needs [search] and [world] sections")
    if scenario.uav.count < 1:
        raise ValueError(f"uav.count: the search mission needs UAVs, got {scenario.uav.count}")
    seed = scenario.seed if seed is None else int(seed)
    duration = float(scenario.duration_s if duration_s is None else duration_s)
    wcfg = scenario.world
    scfg = scenario.search
    wall0 = time.perf_counter()
    world = World(wcfg, seed)
    ctrl = SearchController(scfg, wcfg.area, wcfg.threats, wcfg.sensor, scenario.uav, seed)
    metrics = SearchMetrics(world.target_ids, ctrl.searchable, 1.5 * wcfg.area.cell_size_m)
    _, _, state = initial_states(scenario, seed)
    ids = [scenario.uav.sysid_base + k for k in range(scenario.uav.count)]
    monitor = SeparationMonitor.from_config(scenario.safety, None)
    id_array = np.asarray(ids, dtype=np.int64)
    params = UavParams.from_airframes([scenario.uav.airframe] * len(ids))
    dt = 1.0 / physics_hz
    # endurance t_max (6.3.1.1): past it the UAVs stop searching (they would be heading home)
    endurance_s = scenario.uav.airframe.endurance_s or math.inf
    obs_period = 1.0 / wcfg.sensor.rate_hz
    n_steps = round(duration / dt)
    next_decision = next_obs = next_sample = 0.0
    plans: dict[int, TrackPlan] = {}
    inside = np.zeros(len(ids), dtype=bool)
    path_m = 0.0
    detections_total = 0
    track_t: list[float] = []
    track_pos: list[list[list[float]]] = []
    snapshots = MapSnapshots(snapshots_s)
    for step in range(n_steps + 1):
        t = step * dt
        monitor.update(t, uav_pos_ned_m=state[:, NORTH : DOWN + 1], uav_ids=id_array)
        flying = t < endurance_s
        if t >= next_obs - 1e-9 and flying:
            looks = world.observe_many(state[:, NORTH : DOWN + 1], t)
            for k, uid in enumerate(ids):
                cells, det = looks[k]
                metrics.observe_cells(cells)
                found = ctrl.ingest(uid, t, state[k, NORTH : EAST + 1], cells, det)
                if found:
                    detections_total += len(found)
                    metrics.on_detections(t, found, world.target_positions_ne_m())
            next_obs += obs_period
        if t >= next_sample - 1e-9:
            metrics.sample(t, ctrl.entropy_bits())
            track_t.append(t)
            track_pos.append(state[:, NORTH : DOWN + 1].round(1).tolist())
            snapshots.maybe_take(t, ctrl)
            next_sample += SAMPLE_PERIOD_S
        if step == n_steps:
            break
        if t >= next_decision - 1e-9 and flying:
            states = {
                uid: UavSearchState(
                    (float(state[k, NORTH]), float(state[k, EAST])),
                    float(state[k, CHI]),
                    float(state[k, V]),
                )
                for k, uid in enumerate(ids)
            }
            plans = ctrl.decide(t, states)
            next_decision += scfg.decision_period_s
        prev = state[:, NORTH : EAST + 1].copy()
        if flight == "kinematic":
            state = _kinematic_state(plans, ids, t + dt)
        else:
            vel = np.array(
                [
                    track_velocity_command(plans[u], state[k, NORTH : EAST + 1], t)
                    for k, u in enumerate(ids)
                ]
            )
            alt = np.array([plans[u].altitude_m for u in ids])
            gamma_c = climb_gamma(state, alt, params.flight_path_max_rad)
            thrust, n, mu = velocity_vector_control(
                state,
                np.hypot(vel[:, 0], vel[:, 1]),
                gamma_c,
                np.arctan2(vel[:, 1], vel[:, 0]),
                params,
            )
            state = step_uav(state, thrust, n, mu, dt, params)
        path_m += float(np.sum(np.linalg.norm(state[:, NORTH : EAST + 1] - prev, axis=1)))
        now_inside = world.violations(state[:, NORTH : DOWN + 1])
        for _ in range(int(np.count_nonzero(now_inside & ~inside))):
            metrics.on_violation()
        inside = now_inside
    summary = {**metrics.summary(path_m, ctrl.decision_ms), **monitor.summary(ugv=False)}
    series: dict[str, Any] = dict(metrics.series)
    series["tracks"] = {"t_s": track_t, "uav_ids": ids, "uav_pos_ned_m": track_pos}
    if snapshots.taken:
        series["map_snapshots"] = snapshots.taken
    extra = {
        "t_95_coverage_s": metrics.time_to_coverage(0.95),
        "planner": scfg.planner,
        "planner_options": asdict(scfg.options()),
        "flight": flight,
        "decisions": len(ctrl.decision_ms),
        "detections_declared": len(ctrl.detections()),
        "declaration_events": detections_total,
        "rejected_observations": ctrl.rejected,
        "wall_s": time.perf_counter() - wall0,
    }
    return SearchRun(scenario, seed, summary, series, extra, controller=ctrl, world=world)

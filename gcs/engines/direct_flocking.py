"""The `direct` engine for the flocking mission: one process, lockstep, no sockets.

The same `FlockingController` the MAVLink planner loop uses, stepping the simulator's own
models (vehicles_sim.dynamics / autopilot), with the network of section 6.2.5 emulated as
per-message delays and losses in simulated time:
- UGV -> control center status reports (tau_gc) at telemetry rate, stamped with vehicle time;
- control center -> UGV predictive sequences (tau_cg) into each rover's input buffer;
- control center -> UAV group centre (tau_ca) into each UAV's centre buffer; each UAV runs the
  velocity-vector guidance on board at `flocking.uav.rate_hz` from the newest centre it holds
  (6.2.5.3), knowing the other UAVs' states for the priority avoidance.
Separation is judged on the simulated truth at every physics step by the one monitor
(gcs/swarm/safety.py): its whole-run `safety_*` keys sit in the summary next to the
steady-state ones.
Everything random (spawn, delays, losses, the optimizer) comes from one seed.
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gcs.config.network import LinkImpairment
from gcs.config.scenario import Scenario
from gcs.domain.protocol import MAX_SEQUENCE_ELEMENTS
from gcs.engines.results import write_results
from gcs.swarm.flocking.controller import FlockingController, UavStates
from gcs.swarm.flocking.delay_buffers import CentreBuffer, FleetInputBuffer, UgvCentre, UgvStatus
from gcs.swarm.flocking.metrics import FlockingRecorder
from gcs.swarm.safety import SeparationMonitor
from vehicles_sim.autopilot import velocity_vector_control
from vehicles_sim.dynamics import UavParams, step_uav, step_ugv
from vehicles_sim.spawn import initial_states as sim_initial_states
from vehicles_sim.spawn import seeded

Array = NDArray[np.float64]

TRACK_HZ = 1.0


@dataclass(frozen=True)
class FlockingRun:
    """What a direct run produces: the results.json summary and the time series."""

    scenario: Scenario
    seed: int
    summary: dict[str, Any]
    series: dict[str, Any]

    def write(self, out_dir: str | Path) -> Path:
        """Write DIR/results.json."""
        return write_results(
            out_dir, self.scenario.name, self.seed, "direct", self.summary, self.series
        )


class _Link:
    """One direction of the emulated network: seeded delay (fixed or uniform) and loss."""

    def __init__(self, imp: LinkImpairment, rng: np.random.Generator) -> None:
        self.imp = imp
        self.rng = rng

    def arrival(self, t_s: float) -> float | None:
        """When a message sent at t_s arrives, or None if it is lost."""
        if self.imp.loss > 0.0 and self.rng.random() < self.imp.loss:
            return None
        if self.imp.delay_mode == "random":
            return t_s + float(self.rng.uniform(0.0, self.imp.delay_s))
        return t_s + self.imp.delay_s


def initial_states(scenario: Scenario, seed: int) -> tuple[Array, Array, Array]:
    """UGV positions (N, 2), velocities (N, 2) and UAV states (M, 6) for a run.

    Drawn by the simulator's own spawn sampler; random spawns use `spawn_seed(spawn.seed,
    seed)`. UAV speeds are kept inside the airframe's [v_min, v_max].
    """
    ugv = sim_initial_states(seeded(scenario.ugv.spawn, seed), scenario.ugv.count)
    uav = sim_initial_states(seeded(scenario.uav.spawn, seed), scenario.uav.count)
    af = scenario.uav.airframe
    uav_state = uav.uav_state() if scenario.uav.count else np.zeros((0, 6))
    if len(uav_state):
        uav_state[:, 0] = np.clip(uav_state[:, 0], af.v_min_m_s, af.v_max_m_s)
    return ugv.pos_ned_m[:, :2].copy(), ugv.velocity_ne_m_s(), uav_state


def run_direct_flocking(
    scenario: Scenario,
    seed: int | None = None,
    duration_s: float | None = None,
    record_hz: float = 10.0,
) -> FlockingRun:
    """Run the flocking mission in lockstep and return its metrics (deterministic for a seed)."""
    if scenario.flocking is None:
        raise ValueError(f"scenario {scenario.name!r} has no [flocking] section")
    cfg = scenario.flocking
    seed = scenario.seed if seed is None else int(seed)
    duration = scenario.duration_s if duration_s is None else float(duration_s)
    if not duration > 0.0:
        raise ValueError(f"duration_s must be > 0, got {duration}")
    physics_hz = scenario.sim.physics_hz
    dt = 1.0 / physics_hz

    def every(rate_hz: float) -> int:
        return max(1, round(physics_hz / rate_hz))

    telemetry_every = every(scenario.sim.telemetry_hz)
    control_every = every(1.0 / cfg.period_s)
    guidance_every = every(cfg.uav.rate_hz)
    record_every = every(record_hz)
    track_every = every(TRACK_HZ)

    streams = np.random.SeedSequence(seed).spawn(4)
    net_rng = np.random.default_rng(streams[0])
    links = {d: _Link(scenario.network.impairment(d), net_rng) for d in ("gc", "cg", "ca")}
    controller = FlockingController(cfg, scenario.ugv, scenario.uav, seed)

    ugv_pos, ugv_vel, uav = initial_states(scenario, seed)
    n_ugv, n_uav = len(ugv_pos), len(uav)
    if n_ugv == 0:
        raise ValueError(f"scenario {scenario.name!r} has no UGVs to flock")
    ugv_ids = np.arange(scenario.ugv.sysid_base, scenario.ugv.sysid_base + n_ugv)
    uav_ids = np.arange(scenario.uav.sysid_base, scenario.uav.sysid_base + n_uav)
    mode = "timed" if cfg.delay_compensation else "first"
    inputs = FleetInputBuffer(n_ugv, cfg.n_tau, MAX_SEQUENCE_ELEMENTS, mode)
    row_of = {int(u): r for r, u in enumerate(ugv_ids)}
    centre_buffers = [CentreBuffer() for _ in range(n_uav)]
    params = UavParams.from_airframes([scenario.uav.airframe] * n_uav) if n_uav else None
    uav_cmd = uav[:, :3].copy()

    recorder = FlockingRecorder(cfg.d_m, cfg.range_m)
    monitor = SeparationMonitor.from_config(scenario.safety, cfg.d_m)
    tracks: dict[str, list[Any]] = {
        "t_s": [],
        "ugv_pos_ne_m": [],
        "uav_pos_ned_m": [],
        "leader_pos_ne_m": [],
    }
    events: list[tuple[float, int, str, Any]] = []
    order = itertools.count()

    steps = round(duration * physics_hz)
    cached_block, braking = -1, True
    acc = np.zeros((n_ugv, 2))
    for step in range(steps + 1):
        t = step * dt
        monitor.update(t, ugv_pos, uav[:, 3:6] if n_uav else None, ugv_ids, uav_ids)
        if step % telemetry_every == 0:
            _, _, active, _ = inputs.select(t)
            for r in range(n_ugv):
                arr = links["gc"].arrival(t)
                if arr is not None:
                    payload = (
                        int(ugv_ids[r]),
                        ugv_pos[r].copy(),
                        ugv_vel[r].copy(),
                        t,
                        int(active[r]),
                    )
                    heapq.heappush(events, (arr, next(order), "status", payload))
        fresh = _deliver(events, t, controller, inputs, row_of, centre_buffers)
        if step % control_every == 0 and len(controller.status):
            plan = controller.plan_ugvs(t)
            recorder.record_control_step(t, plan.compute_s, plan.compute_cpu_s)
            for k, uid in enumerate(plan.ids):
                arr = links["cg"].arrival(t)
                if arr is not None:
                    msg = (int(uid), plan.plan_id, plan.t0_s, plan.dt_s, plan.acc_ne_m_s2[k])
                    heapq.heappush(events, (arr, next(order), "plan", msg))
            for j in range(n_uav):
                arr = links["ca"].arrival(t)
                if arr is not None:
                    heapq.heappush(events, (arr, next(order), "centre", (j, plan.centre)))
            fresh |= _deliver(events, t, controller, inputs, row_of, centre_buffers)
        if n_uav and step % guidance_every == 0:
            cmd = controller.guide_uavs(
                t, UavStates(uav_ids, uav), [b.latest for b in centre_buffers]
            )
            uav_cmd = np.column_stack([cmd.speed_m_s, cmd.gamma_rad, cmd.chi_rad])
        if step % record_every == 0:
            lp, lv = controller.leader_state(t)
            recorder.record(
                t,
                ugv_pos,
                ugv_vel,
                lp,
                lv,
                uav[:, 3:6] if n_uav else None,
                uav[:, 0] if n_uav else None,
            )
        if step % track_every == 0:
            tracks["t_s"].append(t)
            tracks["ugv_pos_ne_m"].append(np.round(ugv_pos, 2).tolist())
            tracks["uav_pos_ned_m"].append(np.round(uav[:, 3:6], 1).tolist())
            tracks["leader_pos_ne_m"].append(np.round(controller.leader_state(t)[0], 2).tolist())
        if step == steps:
            break
        # The buffered element only changes on a new plan or an element boundary; braking
        # (nothing covers now) depends on the velocity, so it is recomputed every step.
        block = math.floor(t / cfg.period_s + 1e-9)
        if fresh or block != cached_block or braking:
            acc, covered = inputs.command(t, ugv_vel, scenario.ugv.accel_max_m_s2, dt)
            cached_block, braking = block, not bool(covered.all())
        ugv_pos, ugv_vel = step_ugv(
            ugv_pos, ugv_vel, acc, dt, scenario.ugv.accel_max_m_s2, scenario.ugv.speed_max_m_s
        )
        if n_uav:
            thrust, n_load, mu = velocity_vector_control(
                uav, uav_cmd[:, 0], uav_cmd[:, 1], uav_cmd[:, 2], params
            )
            uav = step_uav(uav, thrust, n_load, mu, dt, params)

    series = recorder.series()
    series["tracks"] = tracks
    return FlockingRun(scenario, seed, {**recorder.summary(), **monitor.summary()}, series)


def _deliver(
    events: list[tuple[float, int, str, Any]],
    t_s: float,
    controller: FlockingController,
    inputs: FleetInputBuffer,
    row_of: dict[int, int],
    centre_buffers: list[CentreBuffer],
) -> bool:
    """Hand every message that has arrived by t_s to its receiver; True if a plan arrived.

    Status reports arriving together are ingested as one batch, in arrival order (so when
    one rover's reports both arrive, the newer stamp still wins in the status buffer).
    """
    plan_arrived = False
    batch: list[tuple[int, Array, Array, float, int]] = []

    def flush() -> None:
        if not batch:
            return
        newest: dict[int, tuple[int, Array, Array, float, int]] = {}
        for rep in batch:
            held = newest.get(rep[0])
            if held is None or rep[3] > held[3]:
                newest[rep[0]] = rep
        reps = list(newest.values())
        controller.ingest(
            UgvStatus(
                np.array([r[0] for r in reps]),
                np.array([r[1] for r in reps]),
                np.array([r[2] for r in reps]),
                np.array([r[3] for r in reps]),
                np.array([r[4] for r in reps]),
            )
        )
        batch.clear()

    while events and events[0][0] <= t_s + 1e-12:
        _, _, kind, payload = heapq.heappop(events)
        if kind == "status":
            batch.append(payload)
        elif kind == "plan":
            uid, plan_id, t0, pdt, acc = payload
            plan_arrived |= inputs.push(row_of[uid], plan_id, t0, pdt, acc)
        else:
            j, centre = payload
            assert isinstance(centre, UgvCentre)
            centre_buffers[j].push(centre)
    flush()
    return plan_arrived

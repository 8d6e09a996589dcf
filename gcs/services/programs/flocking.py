"""The flocking mission (chapter 6.2) on the live MAVLink fleet: the control center's loop.

Every period T (simulated time) it collects the UGVs' latest telemetry into the status buffer
(stamps converted from each vehicle's clock by its TIMESYNC offset), runs the same
`FlockingController` the direct engine runs, sends every UGV its whole predictive sequence as
SWARM_ACCEL_SEQUENCE (vehicle-clock start time, so the rover's input buffer executes it on
time even when it arrives late) and the UGV group centre to every UAV as FOLLOW_TARGET (the
UAV's centre buffer, 6.2.5.3). At `flocking.uav.rate_hz` it computes the UAVs' velocity-vector
guidance (6.28) from their telemetry and streams it as standard velocity setpoints; the
simulated autopilot turns them into T, n, mu. Guidance runs here, where every UAV's state is
known for the priority avoidance; a UAV whose setpoints stop follows the newest centre it holds.

Mission time starts at 0 when the fleet is armed and excludes pauses; the virtual leader moves
on mission time. Metrics are computed from telemetry: that is all the control center knows.
"""

from __future__ import annotations

import asyncio
import logging
import math
import time
from collections.abc import Iterable
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from gcs.config.scenario import Scenario
from gcs.domain.frames import GeoOrigin
from gcs.domain.ids import VehicleId
from gcs.domain.protocol import FOLLOW_POS_VEL, MAX_SEQUENCE_ELEMENTS
from gcs.domain.state import LinkState, VehicleKind, VehicleState
from gcs.link.codec import Received
from gcs.link.dialect import swarmgcs as mav
from gcs.services.control_center import ControlCenter
from gcs.services.mission_sink import RecoveryInfo
from gcs.services.programs.base import Loop, MissionProgramBase
from gcs.services.programs.payloads import MetricsPayload, OverlayPayload
from gcs.services.programs.planner import PlannerProcess
from gcs.swarm.flocking.controller import FlockingController, UavStates, UgvPlan
from gcs.swarm.flocking.delay_buffers import UgvStatus
from gcs.swarm.flocking.metrics import FlockingRecorder
from gcs.swarm.flocking.uav_prediction import LatencyEstimator

log = logging.getLogger(__name__)

UNCOMPENSATED_HOLD_MS = 60_000  # element 0 stays valid until replaced


def ne_rows(values: Iterable[tuple[float, float, float] | None]) -> NDArray[np.float64]:
    """(N, 2) north/east of telemetry vectors (callers pass only vehicles that have them)."""
    rows = []
    for v in values:
        assert v is not None
        rows.append((v[0], v[1]))
    return np.array(rows, dtype=np.float64).reshape(-1, 2)


def ned_rows(values: Iterable[tuple[float, float, float] | None]) -> NDArray[np.float64]:
    """(N, 3) of telemetry vectors (callers pass only vehicles that have them)."""
    rows = []
    for v in values:
        assert v is not None
        rows.append(v)
    return np.array(rows, dtype=np.float64).reshape(-1, 3)


def uav_state_row(s: VehicleState) -> list[float]:
    """[v, gamma, chi, north, east, down] from LOCAL_POSITION_NED telemetry (no wind)."""
    assert s.pos_ned_m is not None and s.vel_ned_m_s is not None
    vn, ve, vd = s.vel_ned_m_s
    horiz = math.hypot(vn, ve)
    return [
        math.sqrt(horiz * horiz + vd * vd),
        math.atan2(-vd, horiz),
        math.atan2(ve, vn),
        *s.pos_ned_m,
    ]


class FlockingProgram(MissionProgramBase):
    """RHC flocking of the UGVs and velocity-vector tracking by the UAVs, over MAVLink."""

    kind = "flocking"
    vehicle_kinds: ClassVar[tuple[VehicleKind, ...]] = (VehicleKind.UGV, VehicleKind.UAV)

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        if scenario.flocking is None:
            raise ValueError("scenario has no [flocking] section")
        super().__init__(scenario, cc, seed)
        self.cfg = scenario.flocking
        # Guidance and the leader's path are cheap and stateless: computed here. The RHC (with
        # its status buffer and input-buffer replica) lives in the planner process.
        self.controller = FlockingController(self.cfg, scenario.ugv, scenario.uav, seed)
        self._uav_latency = LatencyEstimator()
        self._planner_args = (self.cfg, scenario.ugv, scenario.uav, seed)
        self.planner: PlannerProcess[FlockingController] | None = None
        self.recorder = FlockingRecorder(self.cfg.d_m, self.cfg.range_m)
        self._last_metric_t = -math.inf
        self.origin = GeoOrigin(scenario.home.lat_deg, scenario.home.lon_deg, scenario.home.alt_m)
        self.last_plan: UgvPlan | None = None
        self.plans_sent = 0
        self.sequence_len = min(self.cfg.sequence_length, MAX_SEQUENCE_ELEMENTS)
        self.skipped_stale = 0
        self.plan_lateness_s: list[float] = []  # mission time at issue minus the period boundary
        # the plan each rover reports executing (SWARM_SEQUENCE_STATUS): its downlink delay
        self._active_plan: dict[VehicleId, int] = {}
        self.tap("SWARM_SEQUENCE_STATUS", self._on_sequence_status)
        self.tracks: dict[str, list[Any]] = {
            "t_s": [],
            "ugv_pos_ne_m": [],
            "uav_pos_ned_m": [],
            "leader_pos_ne_m": [],
        }

    def _recover(self, info: RecoveryInfo) -> None:
        self.recorder.samples.extend(info.metrics)

    # -- fleet views -------------------------------------------------------------------------------
    def _usable(self, kind: VehicleKind) -> list[VehicleState]:
        """Vehicles the flock plans with: connected, or with a position fresher than the
        liveness timeout. On a lossy link heartbeats go missing for 3.5 s now and then while
        position telemetry (5-10 Hz) still arrives; dropping such a rover from the plan would
        also drop it as an obstacle for its neighbours."""
        now = self.cc.clock.now_s()
        fresh_s = self.cc.heartbeat_timeout_s
        return [
            s
            for s in self.cc.store.of_kind(kind, connected_only=False)
            if s.pos_ned_m is not None
            and s.vel_ned_m_s is not None
            and s.clock_offset_s is not None
            and (
                s.link_state == LinkState.CONNECTED
                or (s.pos_received_s is not None and now - s.pos_received_s <= fresh_s)
            )
        ]

    def _on_sequence_status(self, vid: VehicleId, msg: Received) -> None:
        self._active_plan[vid] = int(msg.plan_id)

    async def _fresh_fleet(
        self, timeout_s: float = 30.0
    ) -> tuple[list[VehicleState], list[VehicleState], UgvStatus]:
        """UGVs with fresh states (and UAVs) right now; waits out a momentary gap."""
        deadline = time.monotonic() + max(self.cc.clock.wall_s(timeout_s), 5.0)
        while True:
            ugvs, uavs = self._usable(VehicleKind.UGV), self._usable(VehicleKind.UAV)
            status = self._status(ugvs)
            if len(status.ids):
                return ugvs, uavs, status
            if time.monotonic() > deadline:
                raise RuntimeError(f"no UGV with a fresh state within {timeout_s:g} s")
            await asyncio.sleep(0.05)

    def _status(self, ugvs: list[VehicleState]) -> UgvStatus:
        stale_after = 3.0 * self.cfg.period_s * max(1, self.cfg.n_tau)
        now = self.cc.clock.now_s()
        rows = []
        for s in ugvs:
            assert s.pos_time_s is not None and s.clock_offset_s is not None
            if s.pos_received_s is not None and now - s.pos_received_s > stale_after:
                self.skipped_stale += 1
                continue
            rows.append((s.id.numeric, s, self.clock.vehicle_to_mission(s.id, s.pos_time_s)))
        return UgvStatus(
            ids=np.array([r[0] for r in rows], dtype=np.int64),
            pos_ne_m=ne_rows(r[1].pos_ned_m for r in rows),
            vel_ne_m_s=ne_rows(r[1].vel_ned_m_s for r in rows),
            stamp_s=np.array([r[2] for r in rows], dtype=float),
            active_plan_id=np.array(
                [self._active_plan.get(r[1].id, 0) for r in rows], dtype=np.int64
            ),
        )

    # -- commands ----------------------------------------------------------------------------------
    def _send_plan(
        self, plan: UgvPlan, ugvs: dict[int, VehicleState], uavs: list[VehicleState]
    ) -> None:
        n = self.sequence_len
        dt_ms = round(plan.dt_s * 1000)
        if not self.cfg.delay_compensation:
            # The uncompensated baseline (6.2.5 without buffers): each rover applies element 0
            # of the newest plan it has, for as long as no newer one arrives.
            n, dt_ms = 1, UNCOMPENSATED_HOLD_MS
        pad = MAX_SEQUENCE_ELEMENTS
        for row, uid in enumerate(plan.ids.tolist()):
            s = ugvs.get(int(uid))
            if s is None or s.clock_offset_s is None:
                continue
            acc = plan.acc_ne_m_s2[row, :n]
            t0_vehicle = self.clock.mission_to_vehicle(s.id, plan.t0_s)
            if t0_vehicle is None:
                continue
            msg = mav.MAVLink_swarm_accel_sequence_message(
                s.id.sysid,
                1,
                max(0, round(t0_vehicle * 1e6)),
                plan.plan_id,
                dt_ms,
                len(acc),
                [float(x) for x in acc[:, 0]] + [0.0] * (pad - len(acc)),
                [float(x) for x in acc[:, 1]] + [0.0] * (pad - len(acc)),
            )
            if self.send(s.id, msg, self.cfg.plan_copies):
                self.plans_sent += 1
        c = plan.centre
        lat, lon, alt = self.origin.ned_to_geodetic(float(c.pos_ne_m[0]), float(c.pos_ne_m[1]), 0.0)
        for s in uavs:
            if s.clock_offset_s is None:
                continue
            stamp_v = self.clock.mission_to_vehicle(s.id, c.stamp_s)
            if stamp_v is None:
                continue
            stamp_ms = max(0, round(stamp_v * 1000))
            self.send(
                s.id,
                mav.MAVLink_follow_target_message(
                    stamp_ms,
                    FOLLOW_POS_VEL,
                    round(lat * 1e7),
                    round(lon * 1e7),
                    float(alt),
                    [float(c.vel_ne_m_s[0]), float(c.vel_ne_m_s[1]), 0.0],
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0],
                    0,
                ),
                self.cfg.plan_copies,
            )

    async def _plan(self, t_s: float, ugvs: list[VehicleState], uavs: list[VehicleState]) -> None:
        """One control step at mission time t_s: plan, remember, send."""
        assert self.planner is not None
        plan = await self.planner.call(FlockingController.plan_ugvs, t_s, self._status(ugvs))
        self.last_plan = plan
        self._send_plan(plan, {s.id.numeric: s for s in ugvs}, uavs)

    def _hold_course(self, uavs: list[VehicleState]) -> None:
        """UAVs keep their current velocity until the next guidance step."""
        for s in uavs:
            assert s.vel_ned_m_s is not None
            self.velocity_setpoint(s.id, s.vel_ned_m_s)

    # -- lifecycle hooks ------------------------------------------------------------------------
    async def _take_fleet(self) -> list[VehicleId]:
        want = {VehicleKind.UGV: self.scenario.ugv.count, VehicleKind.UAV: self.scenario.uav.count}
        have = await self._await_vehicles(want, self._usable, VehicleKind.UGV)
        return [s.id for s in have[VehicleKind.UGV] + have[VehicleKind.UAV]]

    async def _start_planner(self) -> None:
        self.planner = PlannerProcess(FlockingController, *self._planner_args)
        await self.planner.ready()

    def _close_planner(self) -> None:
        if self.planner is not None:
            self.planner.close()

    async def _prepare(self) -> None:
        ugvs, uavs, _ = await self._fresh_fleet()
        await self._plan(self.mission_time(), ugvs, uavs)
        self._hold_course(uavs)

    def _loops(self) -> list[Loop]:
        return [
            ("plan", self._plan_loop()),
            ("guidance", self._guidance_loop()),
            ("metrics", self._metrics_loop()),
        ]

    async def _replan(self) -> None:
        ugvs = self._usable(VehicleKind.UGV)
        uavs = self._usable(VehicleKind.UAV)
        if ugvs and self.planner is not None:
            await self._plan(self.mission_time(), ugvs, uavs)
        self._hold_course(uavs)

    async def _finish(self) -> str:
        return f"flew {self.scenario.duration_s:g} s of mission time"

    # -- loops -------------------------------------------------------------------------------------
    async def _plan_loop(self) -> None:
        period = self.cfg.period_s
        k = int(self.mission_time() / period) + 1
        while True:
            await self._resumed.wait()
            target = k * period
            wait = target - self.mission_time()
            if wait > 0:
                await self.cc.clock.sleep(wait)
                continue
            ugvs = self._usable(VehicleKind.UGV)
            uavs = self._usable(VehicleKind.UAV)
            status = self._status(ugvs)
            if len(status.ids):
                assert self.planner is not None
                plan = await self.planner.call(FlockingController.plan_ugvs, target, status)
                self.plan_lateness_s.append(self.mission_time() - target)
                self.last_plan = plan
                self.recorder.record_control_step(target, plan.compute_s)
                self._send_plan(plan, {s.id.numeric: s for s in ugvs}, uavs)
            k = max(k + 1, int(self.mission_time() / period) + 1)

    async def _guidance_loop(self) -> None:
        period = 1.0 / self.cfg.uav.rate_hz
        while True:
            await self._resumed.wait()
            uavs = self._usable(VehicleKind.UAV)
            plan = self.last_plan
            if uavs and plan is not None:
                now = self.mission_time()
                states = UavStates(
                    np.array([s.id.numeric for s in uavs], dtype=np.int64),
                    np.array([uav_state_row(s) for s in uavs], dtype=float),
                )
                stamps = np.array([self._state_time(s, now) for s in uavs])
                fixed = self.cfg.uav.downlink_delay_s
                for s, t in zip(uavs, stamps, strict=True):
                    self._uav_latency.observe(s.id.numeric, float(t), now)
                down = np.array(
                    [
                        fixed if fixed is not None else self._uav_latency.estimate(s.id.numeric)
                        for s in uavs
                    ]
                )
                cmd = self.controller.guide_uavs(now, states, plan.centre, stamps, down)
                for row, s in enumerate(uavs):
                    self.velocity_setpoint(s.id, cmd.vel_ned_m_s[row])
            await self.cc.clock.sleep(period)

    def _state_time(self, s: VehicleState, now: float) -> float:
        """The mission time a state was measured at (its vehicle stamp; now if it has none)."""
        if s.pos_time_s is None:
            return now
        return min(now, self.clock.vehicle_to_mission(s.id, s.pos_time_s))

    def _aligned(
        self, ugvs: list[VehicleState], uavs: list[VehicleState]
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """The fleet's states at one common mission time, for metrics.

        Telemetry arrives late (network delay) and unevenly (loss): comparing it with the
        leader *now*, or rovers whose states are seconds apart in age with each other, would
        measure the network, not the flock (a delay of one period alone reads as a large
        leader error). The common time is the median of the states' own times (vehicle clock
        -> mission time); each state is carried to it along its velocity (ages differ by a
        telemetry period or a lost packet or two, so the correction is short).
        """
        now = self.mission_time()

        def own_time(s: VehicleState) -> float:
            return self._state_time(s, now)

        t_ugv = np.array([own_time(s) for s in ugvs])
        t = float(np.median(t_ugv))
        t = max(t, self._last_metric_t)  # keep sample times increasing
        self._last_metric_t = t
        ugv_pos = ne_rows(s.pos_ned_m for s in ugvs)
        ugv_vel = ne_rows(s.vel_ned_m_s for s in ugvs)
        ugv_pos = ugv_pos + ugv_vel * (t - t_ugv)[:, None]
        uav_pos = ned_rows(s.pos_ned_m for s in uavs)
        if len(uavs):
            t_uav = np.array([own_time(s) for s in uavs])
            uav_vel = ned_rows(s.vel_ned_m_s for s in uavs)
            uav_pos = uav_pos + uav_vel * (t - t_uav)[:, None]
        return t, ugv_pos, uav_pos

    async def _metrics_loop(self) -> None:
        next_t = self.mission_time()
        while True:
            await self._resumed.wait()
            ugvs = self._usable(VehicleKind.UGV)
            uavs = self._usable(VehicleKind.UAV)
            if ugvs:
                t, ugv_pos, uav_pos = self._aligned(ugvs, uavs)
                lp, lv = self.controller.leader_state(t)
                uav_speed = np.array([uav_state_row(s)[0] for s in uavs], dtype=float)
                self.tracks["t_s"].append(t)
                self.tracks["ugv_pos_ne_m"].append(np.round(ugv_pos, 2).tolist())
                self.tracks["uav_pos_ned_m"].append(np.round(uav_pos, 1).tolist())
                self.tracks["leader_pos_ne_m"].append(np.round(np.asarray(lp), 2).tolist())
                sample = self.recorder.record(
                    t,
                    ugv_pos,
                    ne_rows(s.vel_ned_m_s for s in ugvs),
                    np.asarray(lp),
                    np.asarray(lv),
                    uav_pos if len(uavs) else None,
                    uav_speed if len(uavs) else None,
                )
                self.sink.metric(t, sample)
            next_t += 1.0  # 1 Hz of mission time, on absolute deadlines
            lag = self.mission_time() - next_t
            if lag > 1.0:  # fell behind (a loaded machine): skip, don't burst
                next_t += math.floor(lag)
            await self.cc.clock.sleep(max(0.0, next_t - self.mission_time()))

    # -- views ------------------------------------------------------------------------------------
    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series) in the direct engine's results.json layout."""
        series = self.recorder.series()
        series["tracks"] = self.tracks
        return {**self.recorder.summary(), **self.safety_summary()}, series

    def metrics(self) -> MetricsPayload:
        """Summary so far and series as [[t_s, value], ...] per metric."""
        summary = self.recorder.summary() if self.recorder.samples else {}
        cols = self.recorder.series()
        t = cols.get("t_s", [])
        series = {
            key: [[tt, v] for tt, v in zip(t, vals, strict=False) if isinstance(v, (int, float))]
            for key, vals in cols.items()
            if key not in ("t_s", "control_t_s", "control_step_ms")
            and vals
            and not isinstance(vals[0], (list, np.ndarray))
        }
        series["control_step_ms"] = [
            [tt, v]
            for tt, v in zip(
                cols.get("control_t_s", []), cols.get("control_step_ms", []), strict=False
            )
        ]
        return {"summary": summary, "series": series}

    def overlay(self) -> OverlayPayload:
        """Leader, group centre and each UGV's planned path over the horizon."""
        plan = self.last_plan
        if plan is None:
            return {}
        t = self.mission_time()
        lp, lv = self.controller.leader_state(t)
        cp, cv = plan.centre.predict(t)
        planned: dict[str, list[list[float]]] = {}
        pos, vel = plan.predicted_pos_ne_m.copy(), plan.predicted_vel_ne_m_s.copy()
        path = [pos.copy()]
        for k in range(plan.acc_ne_m_s2.shape[1]):
            acc = plan.acc_ne_m_s2[:, k]
            pos = pos + vel * plan.dt_s + 0.5 * acc * plan.dt_s**2
            vel = vel + acc * plan.dt_s
            path.append(pos.copy())
        stacked = np.stack(path, axis=1)  # (N, L+1, 2)
        for row, uid in enumerate(plan.ids.tolist()):
            vid = VehicleId.from_numeric(uid)
            planned[str(vid)] = stacked[row].round(2).tolist()
        return {
            "leader": {"pos_ne_m": np.asarray(lp).tolist(), "vel_ne_m_s": np.asarray(lv).tolist()},
            "centre": {"pos_ne_m": np.asarray(cp).tolist(), "vel_ne_m_s": np.asarray(cv).tolist()},
            "planned": planned,
            "mission_time_s": t,
        }

"""The cooperative search mission (chapter 6.3) on the live MAVLink fleet.

Each SWARM_SEARCH_OBS part a UAV sends is ingested into the extended search map as it arrives
(parts are self-contained: the cells listed were seen, with their reports), stamped in mission
time through the UAV's clock offset. Every decision period the same `SearchController` the
direct engine uses plans the next track points of every UAV from their telemetry; between
decisions each UAV is flown along its plan by velocity setpoints (the plan's heading plus a
bounded cross-/along-track correction, altitude held on the UAV's layer); the simulated
autopilot limits the turn to the airframe's R_min.

The control center never sees ground truth. What needs it (which detection is which target)
is scored after the mission by the engine, from the simulator's truth log.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import VehicleKind, VehicleState
from gcs.link.codec import Received
from gcs.services.control_center import ControlCenter
from gcs.services.mission_sink import RecoveryInfo
from gcs.services.programs.base import Loop, MissionProgramBase
from gcs.services.programs.payloads import (
    DetectionPayload,
    MetricsPayload,
    OverlayPayload,
)
from gcs.services.programs.planner import PlannerProcess
from gcs.services.programs.search_worker import SearchReport, SearchWorker
from gcs.swarm.search.controller import UavSearchState
from gcs.swarm.search.map import Detection
from gcs.swarm.search.track_plan import TrackPlan, track_velocity_command

log = logging.getLogger(__name__)

GUIDANCE_HZ = 5.0
SAMPLE_PERIOD_S = 10.0
ALTITUDE_GAIN_1_S = 0.2
CLIMB_MAX_M_S = 10.0
CHECKPOINTS_S = (600.0, 1200.0, 1800.0, 2400.0, 3000.0, 3600.0, 4800.0, 6000.0, 7200.0)


@dataclass(frozen=True, slots=True)
class Declared:
    """A detection the map declared (or updated) at mission time t_s, and the vehicle
    (simulator) time of the observation that caused it, for scoring against truth."""

    t_s: float
    vehicle_t_s: float
    detection: dict[str, Any]


def detection_dict(d: Detection) -> DetectionPayload:
    """A Detection as JSON-able data."""
    return {
        "id": d.id,
        "cell": d.cell,
        "pos_ne_m": list(d.pos_ne_m),
        "first_s": d.first_s,
        "last_s": d.last_s,
        "probability": d.probability,
        "prior_id": d.prior_id,
    }


class SearchProgram(MissionProgramBase):
    """DE-RHC (or a baseline) search over MAVLink."""

    kind = "search"
    vehicle_kinds: ClassVar[tuple[VehicleKind, ...]] = (VehicleKind.UAV,)
    supervise_period_s: ClassVar[float] = 5.0

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        if scenario.search is None or scenario.world is None:
            raise ValueError("scenario needs [search] and [world] sections")
        super().__init__(scenario, cc, seed)
        self.cfg = scenario.search
        self.world = scenario.world
        # Prior information only: area, threat zones, sensor model, search.prior. Never targets.
        self._worker_args = (
            self.cfg,
            self.world.area,
            self.world.threats,
            self.world.sensor,
            scenario.uav,
            seed,
        )
        self.planner: PlannerProcess[SearchWorker] | None = None
        self.report: SearchReport | None = None
        self.plans: dict[int, TrackPlan] = {}
        self.declared: list[Declared] = []
        self.samples: dict[str, list[float]] = {
            "t_s": [],
            "coverage_fraction": [],
            "entropy_bits": [],
            "detections": [],
        }
        self.observations = 0
        self.path_length_m = 0.0
        self.violations = 0
        self._inside: dict[VehicleId, bool] = {}
        self._last_pos: dict[VehicleId, tuple[float, float, float]] = {}
        # planned: per sample, the UAVs (numeric ids) the newest decision planned for; a lost
        # UAV leaves it and the rest re-partition the area (search_controller)
        self.tracks: dict[str, list[Any]] = {
            "t_s": [],
            "uav_pos_ned_m": [],
            "uav_ids": [],
            "planned": [],
        }
        self._planned: list[int] = []
        self._vehicle_minus_mission = 0.0
        self.tap("SWARM_SEARCH_OBS", self._on_obs)

    def _recover(self, info: RecoveryInfo) -> None:
        """The crashed control center's samples and declared detections."""
        for row in info.metrics:
            for key in self.samples:
                self.samples[key].append(float(row.get(key, math.nan)))
        for det in info.detections:
            t = float(det.get("declared_s", det.get("first_s", 0.0)))
            self.declared.append(Declared(t, float(det.get("vehicle_t_s", t)), det))

    # -- observations ----------------------------------------------------------------------------
    def _on_obs(self, vid: VehicleId, msg: Received) -> None:
        if not self.clock.started or self.clock.paused or self.planner is None:
            return
        rec = self.cc.store.record(vid)
        if rec is None or rec.clock_offset_s is None:
            return
        count = min(int(msg.count), len(msg.cells))
        cells = np.asarray(msg.cells[:count], dtype=np.int64)
        bits = np.unpackbits(np.asarray(msg.detected, dtype=np.uint8), bitorder="little")
        detected = bits[:count].astype(bool)
        vehicle_t = msg.time_usec / 1e6
        t = self.clock.vehicle_to_mission(vid, vehicle_t)
        pos = (float(msg.pos_n), float(msg.pos_e))
        self.planner.cast(SearchWorker.ingest, vid.numeric, t, pos, cells, detected)
        self.sink.observation(vid.numeric, t, pos, cells, detected)
        self.observations += 1
        self._vehicle_minus_mission = vehicle_t - t

    # -- fleet -------------------------------------------------------------------------------------
    def _uavs(self, kind: VehicleKind = VehicleKind.UAV) -> list[VehicleState]:
        return [
            s
            for s in self.cc.store.of_kind(kind)
            if s.pos_ned_m is not None
            and s.vel_ned_m_s is not None
            and s.clock_offset_s is not None
            and s.id not in self.released
        ]

    @staticmethod
    def _search_state(s: VehicleState) -> UavSearchState:
        assert s.pos_ned_m is not None and s.vel_ned_m_s is not None
        vn, ve, _ = s.vel_ned_m_s
        return UavSearchState(
            (s.pos_ned_m[0], s.pos_ned_m[1]), math.atan2(ve, vn), math.hypot(vn, ve)
        )

    # -- lifecycle hooks ------------------------------------------------------------------------
    async def _take_fleet(self) -> list[VehicleId]:
        want = {VehicleKind.UAV: self.scenario.uav.count}
        have = await self._await_vehicles(want, self._uavs, VehicleKind.UAV)
        ids = [s.id for s in have[VehicleKind.UAV]]
        self.tracks["uav_ids"] = [str(v) for v in ids]
        return ids

    async def _start_planner(self) -> None:
        self.planner = PlannerProcess(SearchWorker, *self._worker_args)
        await self.planner.ready()

    def _close_planner(self) -> None:
        if self.planner is not None:
            self.planner.close()

    async def _replay_recovery(self, info: RecoveryInfo) -> None:
        """Rebuild the map from every recorded observation, in the order they came."""
        assert self.planner is not None
        for vehicle, t, pos, cells, detected in info.observations:
            self.planner.cast(SearchWorker.ingest, vehicle, t, pos, cells, detected)
        self.observations = len(info.observations)

    async def _prepare(self) -> None:
        assert self.planner is not None
        if self._recovery is not None:  # the rebuilt map re-declares what was recorded
            report = await self.planner.call(SearchWorker.report, self.mission_time())
            self._absorb(report, record=False)
        uavs = self._uavs()
        await self._decide(uavs)
        self._guide(uavs)

    def _loops(self) -> list[Loop]:
        return [
            ("decide", self._decision_loop()),
            ("guide", self._guidance_loop()),
            ("sample", self._sample_loop()),
        ]

    async def _replan(self) -> None:
        uavs = self._uavs()
        if uavs and self.planner is not None:
            await self._decide(uavs)
            self._guide(uavs)

    async def _finish(self) -> str:
        assert self.planner is not None
        self._absorb(await self.planner.call(SearchWorker.report, self.mission_time()))
        self._sample()
        n = len(self.report.detections) if self.report else 0
        return f"searched {self.scenario.duration_s:g} s; {n} detections declared"

    # -- planning and flying -----------------------------------------------------------------------
    def _absorb(self, report: SearchReport, record: bool = True) -> None:
        self.report = report
        self.plans.update(report.plans)
        if not record:  # a rebuilt map re-declares what was already recorded
            return
        for t, det in report.found:
            d = detection_dict(det)
            d["declared_s"] = t
            d["vehicle_t_s"] = t + self._vehicle_minus_mission
            self.declared.append(Declared(t, d["vehicle_t_s"], dict(d)))
            self.sink.detection(t, dict(d))
        for why in report.rejected:
            log.warning("search observation rejected: %s", why)

    async def _decide(self, uavs: list[VehicleState]) -> None:
        assert self.planner is not None
        states = {s.id.numeric: self._search_state(s) for s in uavs}
        self._absorb(await self.planner.call(SearchWorker.decide, self.mission_time(), states))
        self._planned = sorted(states)

    def _guide(self, uavs: list[VehicleState]) -> None:
        t = self.mission_time()
        for s in uavs:
            plan = self.plans.get(s.id.numeric)
            if plan is None or s.pos_ned_m is None:
                continue
            vn, ve = (
                float(x) for x in track_velocity_command(plan, np.asarray(s.pos_ned_m[:2]), t)
            )
            target_down = -plan.altitude_m
            vd = float(
                np.clip(
                    ALTITUDE_GAIN_1_S * (target_down - s.pos_ned_m[2]),
                    -CLIMB_MAX_M_S,
                    CLIMB_MAX_M_S,
                )
            )
            self.velocity_setpoint(s.id, (vn, ve, vd))

    async def _decision_loop(self) -> None:
        period = self.cfg.decision_period_s
        k = int(self.mission_time() / period) + 1
        while True:
            await self._resumed.wait()
            wait = k * period - self.mission_time()
            if wait > 0:
                await self.cc.clock.sleep(wait)
                continue
            uavs = self._uavs()
            if uavs:
                await self._decide(uavs)
            k = max(k + 1, int(self.mission_time() / period) + 1)

    async def _guidance_loop(self) -> None:
        while True:
            await self._resumed.wait()
            self._guide(self._uavs())
            await self.cc.clock.sleep(1.0 / GUIDANCE_HZ)

    def _sample(self) -> None:
        t = self.mission_time()
        s = self.samples
        r = self.report
        if r is None:
            return
        s["t_s"].append(t)
        s["coverage_fraction"].append(r.coverage_fraction)
        s["entropy_bits"].append(r.entropy_bits)
        s["detections"].append(float(len(r.detections)))
        self.sink.metric(t, {k: v[-1] for k, v in s.items()})
        by_id = {u.id: u.pos_ned_m for u in self._uavs() if u.pos_ned_m is not None}
        self.tracks["t_s"].append(t)
        self.tracks["planned"].append(list(self._planned))
        self.tracks["uav_pos_ned_m"].append(
            [list(np.round(by_id[v], 1)) if v in by_id else [math.nan] * 3 for v in self.vehicles]
        )

    async def _sample_loop(self) -> None:
        next_sample = (self.samples["t_s"][-1] + SAMPLE_PERIOD_S) if self.samples["t_s"] else 0.0
        while True:
            await self._resumed.wait()
            for u in self._uavs():
                self._odometry(u)
            if self.mission_time() >= next_sample:
                self._sample()
                next_sample += SAMPLE_PERIOD_S
            await self.cc.clock.sleep(1.0)

    def _odometry(self, u: VehicleState) -> None:
        """Path length and threat-zone entries, from telemetry against the prior zones."""
        assert u.pos_ned_m is not None
        last = self._last_pos.get(u.id)
        if last is not None:
            self.path_length_m += math.dist(last[:2], u.pos_ned_m[:2])
        self._last_pos[u.id] = u.pos_ned_m
        pt = np.asarray([u.pos_ned_m[:2]], dtype=float)
        inside = any(bool(z.forbids(pt, -u.pos_ned_m[2])[0]) for z in self.world.threats)
        if inside and not self._inside.get(u.id, False):
            self.violations += 1
            log.warning("%s entered a forbidden zone at %s", u.id, u.pos_ned_m)
        self._inside[u.id] = inside

    # -- views ------------------------------------------------------------------------------------
    def layers(self) -> dict[str, Any]:
        """The extended search map (6.38) as of the last decision."""
        return dict(self.report.layers) if self.report else {}

    def detections(self) -> list[DetectionPayload]:
        """Cells the map believes hold targets."""
        return [detection_dict(d) for d in (self.report.detections if self.report else [])]

    def _coverage_at(self) -> dict[str, float | None]:
        t = np.asarray(self.samples["t_s"])
        cov = self.samples["coverage_fraction"]
        out: dict[str, float | None] = {}
        for c in CHECKPOINTS_S:
            k = int(np.searchsorted(t, c + 1e-9, side="right")) - 1
            out[f"{c:g}"] = (
                float(cov[k]) if k >= 0 and len(t) and t[-1] >= c - SAMPLE_PERIOD_S else None
            )
        return out

    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series); target keys are filled by the engine's truth scoring."""
        dm = self.report.decision_ms if self.report else []
        summary = {
            "coverage_fraction": self._coverage_at(),
            "target_first_detection_s": None,
            "targets_found": None,
            "false_detections": None,
            "threat_violations": self.violations,
            "path_length_m": self.path_length_m,
            "decision_ms_median": float(np.median(dm)) if len(dm) else None,
            **self.safety_summary(),
        }
        series: dict[str, Any] = {k: list(v) for k, v in self.samples.items()}
        series["tracks"] = self.tracks
        return summary, series

    def metrics(self) -> MetricsPayload:
        """Live view: what the control center itself knows (no truth)."""
        s = self.samples
        r = self.report
        summary = {
            "coverage_fraction": r.coverage_fraction if r else 0.0,
            "entropy_bits": r.entropy_bits if r else None,
            "detections_declared": len(r.detections) if r else 0,
            "observations": self.observations,
            "threat_violations": self.violations,
            "path_length_m": self.path_length_m,
        }
        series = {
            k: [[t, v] for t, v in zip(s["t_s"], vals, strict=True)]
            for k, vals in s.items()
            if k != "t_s"
        }
        return {"summary": summary, "series": series}

    def overlay(self) -> OverlayPayload:
        """Area, threat zones and every UAV's planned track points."""
        area = self.world.area
        return {
            "area": {
                "cells_x": area.cells_x,
                "cells_y": area.cells_y,
                "cell_size_m": area.cell_size_m,
            },
            "threats": [
                {
                    "id": z.id,
                    "kind": z.kind,
                    "polygon_ne_m": [list(p) for p in z.polygon_ne_m],
                    "height_m": z.height_m,
                }
                for z in self.world.threats
            ],
            "planned": {
                str(VehicleId.from_numeric(uid)): plan.points_ne_m.round(1).tolist()
                for uid, plan in self.plans.items()
            },
            "mission_time_s": self.mission_time(),
        }

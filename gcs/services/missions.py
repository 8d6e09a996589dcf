"""Missions on the live fleet: create from a scenario, start/pause/resume/abort, observe.

A mission is a record (state machine in gcs.domain.mission) plus a program: the planner loop
for its kind (flocking, search, or hold) running on the control center. Only one mission runs
at a time because the vehicles are shared. Programs expose what the API and dashboard show:
map layers, detections, metrics, and an overlay (leader, group centre, planned tracks).
"""

from __future__ import annotations

import asyncio
import builtins
import contextlib
import itertools
import json
import logging
from collections.abc import Callable, Sequence
from typing import Any

from gcs.config import scenario_from_dict
from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.domain.mission import (
    TERMINAL,
    IllegalTransitionError,
    MissionRecord,
    MissionState,
    Transition,
)
from gcs.services.control_center import ControlCenter
from gcs.services.fleet_store import FleetEvent
from gcs.services.mission_sink import MissionSink, NullSink, RecoveryInfo
from gcs.services.programs.flocking import FlockingProgram
from gcs.services.programs.hold import HoldProgram
from gcs.services.programs.payloads import MissionProgram
from gcs.services.programs.search import SearchProgram

log = logging.getLogger(__name__)


ProgramFactory = Callable[[Scenario, ControlCenter, int], MissionProgram]

# Imported with this module, not at a mission's start: the planners' numpy/scipy imports took
# seconds, and done inside the running event loop they stalled the link (all vehicles lost).
PROGRAMS: dict[str, ProgramFactory] = {
    "flocking": FlockingProgram,
    "search": SearchProgram,
    "none": HoldProgram,
}


def default_program(scenario: Scenario, cc: ControlCenter, seed: int) -> MissionProgram:
    """The program class registered for the scenario's mission kind."""
    return PROGRAMS[scenario.mission](scenario, cc, seed)


class MissionBusyError(IllegalTransitionError):
    """Another mission is already running or paused."""

    def __init__(self, mission_id: str, other: str) -> None:
        Exception.__init__(self, f"mission {mission_id}: mission {other} is already active")
        self.mission_id = mission_id
        self.action = "start"
        self.state = MissionState.CREATED


class Mission:
    """A mission's record, scenario and (once started) its program and task."""

    def __init__(self, record: MissionRecord, scenario: Scenario, seed: int) -> None:
        self.record = record
        self.scenario = scenario
        self.seed = seed
        self.program: MissionProgram | None = None
        self.task: asyncio.Task | None = None
        # (Unix time of mission t = 0, paused seconds so far, Unix time paused at) for recovery
        self.clock: tuple[float | None, float, float | None] = (None, 0.0, None)
        self.released_by = ""  # the operator command that took vehicles from it, if any

    @property
    def id(self) -> str:
        """Mission id."""
        return self.record.id


class MissionManager:
    """All missions of this control center; the API's and the engines' one door to them."""

    def __init__(
        self,
        cc: ControlCenter,
        program_factory: ProgramFactory = default_program,
        on_transition: Callable[[Mission], Any] | None = None,
    ) -> None:
        self.cc = cc
        self.program_factory = program_factory
        self.on_transition = on_transition
        self.sink_factory: Callable[[Mission], MissionSink] | None = None
        self.missions: dict[str, Mission] = {}
        self._ids = itertools.count(1)

    def create(
        self, scenario: Scenario, seed: int | None = None, mission_id: str | None = None
    ) -> Mission:
        """Register a mission (state CREATED); nothing moves until start."""
        mid = mission_id or f"m{next(self._ids)}"
        while mid in self.missions:
            mid = f"m{next(self._ids)}"
        rec = MissionRecord(mid, scenario.name, scenario.mission, created_s=self.cc.clock.now_s())
        mission = Mission(rec, scenario, scenario.seed if seed is None else seed)
        self.missions[mid] = mission
        self._notify(mission)
        return mission

    def get(self, mission_id: str) -> Mission:
        """KeyError names the id when unknown."""
        try:
            return self.missions[mission_id]
        except KeyError:
            raise KeyError(f"no mission {mission_id!r}") from None

    def list(self) -> builtins.list[Mission]:
        """Missions in creation order."""
        return list(self.missions.values())

    def active(self) -> Mission | None:
        """The running or paused mission, if any."""
        for m in self.missions.values():
            if m.record.state in (MissionState.RUNNING, MissionState.PAUSED):
                return m
        return None

    async def act(self, mission_id: str, action: str) -> Mission:
        """start | pause | resume | abort; IllegalTransitionError (-> 409) when not allowed."""
        mission = self.get(mission_id)
        handler = {
            "start": self._start,
            "pause": self._pause,
            "resume": self._resume,
            "abort": self._abort,
        }.get(action)
        if handler is None:
            raise ValueError(f"unknown mission action {action!r}")
        await handler(mission)
        return mission

    def _apply(self, mission: Mission, action: str, reason: str = "") -> None:
        mission.record.apply(action, self.cc.clock.now_s(), reason)
        log.info("mission %s: %s -> %s %s", mission.id, action, mission.record.state, reason)
        self._notify(mission)

    def _notify(self, mission: Mission) -> None:
        if self.on_transition is not None:
            try:
                self.on_transition(mission)
            except Exception:
                log.exception("mission transition listener failed")

    async def _start(self, mission: Mission) -> None:
        other = self.active()
        if other is not None and other is not mission:
            raise MissionBusyError(mission.id, other.id)
        if mission.record.state != MissionState.CREATED:
            raise IllegalTransitionError(mission.id, "start", mission.record.state)
        mission.program = self._program(mission)
        self._apply(mission, "start")
        mission.task = self.cc.spawn(self._run(mission), f"mission-{mission.id}")

    def _program(self, mission: Mission) -> MissionProgram:
        program = self.program_factory(mission.scenario, self.cc, mission.seed)
        program.sink = self.sink_factory(mission) if self.sink_factory else NullSink()
        return program

    def recover(
        self,
        rows: builtins.list[dict[str, Any]],
        load: Callable[[str], RecoveryInfo],
        mark_failed: Callable[[dict[str, Any], str], None],
    ) -> builtins.list[str]:
        """Re-adopt missions a previous control center left running or paused.

        rows are mission rows (gcs.store.db); load(id) rebuilds their history. Each mission
        either resumes on its own clock or is marked failed with the reason (mark_failed);
        returns one line per mission saying which.
        """
        report = []
        for row in rows:
            mid = row["id"]
            try:
                scenario = scenario_from_dict(json.loads(row["scenario_json"]), f"mission {mid}")
            except Exception as exc:  # the stored scenario no longer validates
                report.append(f"{mid}: not resumed: stored scenario invalid: {exc}")
                mark_failed(row, f"recovery: stored scenario invalid: {exc}")
                continue
            state = MissionState(row["state"])
            rec = MissionRecord(
                mid, row["scenario"], row["kind"], state, created_s=row["created_s"] or 0.0
            )
            rec.started_s = row["started_s"]
            mission = Mission(rec, scenario, int(row["seed"]))
            self.missions[mid] = mission
            if row["started_wall"] is None:
                self._apply(mission, "fail", "recovery: the mission had not started flying")
                report.append(f"{mid}: not resumed: it had not started flying")
                continue
            info = load(mid)
            mission.clock = (info.started_wall, info.paused_total_s, info.paused_at_wall)
            mission.program = self._program(mission)
            mission.program.recover(info)
            mission.task = self.cc.spawn(self._run(mission), f"mission-{mid}")
            report.append(f"{mid}: resumed {state.value} at mission time {info.elapsed_s():.1f} s")
            log.warning(
                "recovered mission %s (%s) at t = %.1f s", mid, state.value, info.elapsed_s()
            )
        for n in range(1, len(self.missions) + 2):
            if f"m{n}" not in self.missions:
                self._ids = itertools.count(n)
                break
        return report

    async def _run(self, mission: Mission) -> None:
        assert mission.program is not None
        try:
            reason = await mission.program.run()
        except asyncio.CancelledError:
            raise
        except Exception as exc:
            log.exception("mission %s failed", mission.id)
            await self._make_safe(mission)
            if mission.record.state in (MissionState.RUNNING, MissionState.PAUSED):
                self._apply(mission, "fail", f"{type(exc).__name__}: {exc}")
            return
        if mission.record.state == MissionState.RUNNING:
            self._apply(mission, "complete", reason)

    async def _make_safe(self, mission: Mission) -> None:
        """Leave the mission's vehicles holding; whatever fails here is logged, not raised."""
        if mission.program is None:
            return
        try:
            await mission.program.abort()
        except Exception:
            log.exception("mission %s: the program's abort failed", mission.id)

    async def _pause(self, mission: Mission) -> None:
        if mission.record.state != MissionState.RUNNING or mission.program is None:
            raise IllegalTransitionError(mission.id, "pause", mission.record.state)
        await mission.program.pause()
        self._apply(mission, "pause")

    async def _resume(self, mission: Mission) -> None:
        if mission.record.state != MissionState.PAUSED or mission.program is None:
            raise IllegalTransitionError(mission.id, "resume", mission.record.state)
        await mission.program.resume()
        self._apply(mission, "resume")

    def release(self, vids: Sequence[VehicleId], why: str) -> None:
        """The operator takes vehicles from the active mission (see gcs.services.operator)."""
        mission = self.active()
        if mission is None or mission.program is None:
            return
        taken = mission.program.release(vids)
        if taken:
            detail = f"mission {mission.id} lets go of {', '.join(map(str, taken))}: {why}"
            self.cc.store.emit(FleetEvent(self.cc.clock.now_s(), "operator", None, detail))
            mission.released_by = why

    async def end_if_unmanned(self, why: str) -> None:
        """End the active mission when the operator has taken every vehicle it flew."""
        mission = self.active()
        if mission is None or mission.program is None or not mission.released_by:
            return
        if mission.program.commanded():
            return
        await self._abort(mission, f"operator {why}: every vehicle taken back")

    async def _abort(self, mission: Mission, reason: str = "operator abort") -> None:
        if mission.record.state not in (
            MissionState.CREATED,
            MissionState.RUNNING,
            MissionState.PAUSED,
        ):
            raise IllegalTransitionError(mission.id, "abort", mission.record.state)
        task = mission.task
        if task is not None and not task.done():
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await task
        await self._make_safe(mission)
        if mission.record.state not in TERMINAL:  # the loop may have failed meanwhile
            self._apply(mission, "abort", reason)

    def restore(self, mission: Mission, history: builtins.list[Transition]) -> None:
        """Attach previously recorded transitions (history shown by the API)."""
        mission.record.history[:0] = history

    async def wait(self, mission_id: str) -> Mission:
        """Wait for a started mission's loop to end."""
        mission = self.get(mission_id)
        if mission.task is not None:
            with contextlib.suppress(asyncio.CancelledError):
                await mission.task
        return mission

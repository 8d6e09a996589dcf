"""The one mission lifecycle every live program shares: take the fleet, fly, stop safely.

A program flies a scenario's mission on the live MAVLink fleet. What differs between kinds
(which vehicles, the planner, the first plan, the loops) is a handful of hooks; everything
an operator relies on is written here once:

- run: wait for the fleet and its clocks, start the planner process, tie mission time, send
  the first plan, arm, OFFBOARD, keep OFFBOARD engaged, supervise the loops until the duration.
- pause / resume: the vehicles hold and mission time stops; resume re-plans from where they are.
- abort / safe_hold: stop every loop and leave every vehicle the program commands holding
  (rovers stop, fixed wings loiter). Both are idempotent and never raise: an operator's abort
  must work in any state, including half-way through setup or after a planner crash.
- release: the operator took vehicles back (hold, RTL, land from the API); the program stops
  commanding them (no setpoints, no OFFBOARD re-engagement) for the rest of the mission.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Coroutine, Iterable, Sequence
from typing import Any, ClassVar

from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.domain.protocol import VELOCITY_MASK
from gcs.domain.state import LinkState, VehicleKind, VehicleState
from gcs.link.codec import MAVLinkMessage, Received
from gcs.link.dialect import swarmgcs as mav
from gcs.services.control_center import ControlCenter
from gcs.services.mission_sink import MissionSink, NullSink, RecoveryInfo
from gcs.services.programs.clock import MissionClock
from gcs.services.programs.offboard import OffboardKeeper
from gcs.services.programs.payloads import DetectionPayload, MetricsPayload, OverlayPayload

log = logging.getLogger(__name__)

Loop = tuple[str, Coroutine[Any, Any, None]]


class MissionProgramBase(ABC):
    """The lifecycle of a live mission program; subclasses supply what differs by kind."""

    kind: str
    # vehicle kinds the program commands (pause, abort and the operator act on these)
    vehicle_kinds: ClassVar[tuple[VehicleKind, ...]]
    # how often run() checks the loops and the duration (simulated seconds)
    supervise_period_s: ClassVar[float] = 1.0

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        self.scenario = scenario
        self.cc = cc
        self.seed = seed
        self.clock = MissionClock(cc)
        self._sink: MissionSink = NullSink()
        self._recovery: RecoveryInfo | None = None
        self._resumed = asyncio.Event()
        self._resumed.set()
        self.keeper: OffboardKeeper | None = None
        self.vehicles: list[VehicleId] = []  # taken at start: what the program flies
        self.released: set[VehicleId] = set()  # taken back by the operator
        self._untaps: list[Callable[[], None]] = []
        self._tasks: list[asyncio.Task[None]] = []
        self._stopped = False

    # -- hooks ---------------------------------------------------------------------------------
    @abstractmethod
    async def _take_fleet(self) -> list[VehicleId]:
        """Wait for the vehicles the mission needs; return the ones it will fly."""

    @abstractmethod
    async def _start_planner(self) -> None:
        """Start (and wait for) the planner process."""

    @abstractmethod
    async def _prepare(self) -> None:
        """Before arming: the first plan and setpoints (OFFBOARD needs a setpoint stream)."""

    @abstractmethod
    def _loops(self) -> list[Loop]:
        """The program's loops, run until the duration (each is cancelled at the end)."""

    @abstractmethod
    async def _replan(self) -> None:
        """On resume: plan again from where the vehicles are and stream new setpoints."""

    @abstractmethod
    async def _finish(self) -> str:
        """After the loops: final bookkeeping; return the completion reason."""

    @abstractmethod
    def _close_planner(self) -> None:
        """Stop the planner process (idempotent)."""

    def _recover(self, info: RecoveryInfo) -> None:  # noqa: B027 - optional hook
        """Before run(): absorb what a crashed control center had recorded."""

    async def _replay_recovery(self, info: RecoveryInfo) -> None:  # noqa: B027 - optional hook
        """After the planner started, before mission time is re-tied: rebuild planner state."""

    # -- time and persistence ------------------------------------------------------------------
    @property
    def sink(self) -> MissionSink:
        """Where durable facts go (set by the mission manager)."""
        return self._sink

    @sink.setter
    def sink(self, sink: MissionSink) -> None:
        self._sink = sink
        self.clock.sink = sink

    def recover(self, info: RecoveryInfo) -> None:
        """Continue a mission a crashed control center was flying."""
        self._recovery = info
        self._recover(info)

    def mission_time(self, now_s: float | None = None) -> float:
        """Seconds of mission since the fleet was taken, pauses excluded."""
        return self.clock.now(now_s)

    def tap(self, msg_type: str, callback: Callable[[VehicleId, Received], None]) -> None:
        """Receive a message type from the fleet until the program stops."""
        self._untaps.append(self.cc.ingest.tap(msg_type, callback))

    # -- fleet -----------------------------------------------------------------------------------
    def commanded(self) -> list[VehicleId]:
        """The vehicles this program may command now: taken at start, not released."""
        return [v for v in self.vehicles if v not in self.released]

    def _connected_of_kinds(self) -> list[VehicleId]:
        return [
            s.id
            for s in self.cc.store.snapshot().values()
            if s.kind in self.vehicle_kinds
            and s.link_state == LinkState.CONNECTED
            and s.id not in self.released
        ]

    def _holdable(self) -> list[VehicleId]:
        """Who pause and abort put on hold: every connected vehicle of the program's kinds
        (a vehicle that joined mid-mission may have been planned with), minus released ones."""
        return self._connected_of_kinds()

    async def _await_vehicles(
        self,
        want: dict[VehicleKind, int],
        usable: Callable[[VehicleKind], list[VehicleState]],
        primary: VehicleKind,
        timeout_s: float = 30.0,
    ) -> dict[VehicleKind, list[VehicleState]]:
        """Every wanted vehicle usable with a synchronized clock, or whatever came within the
        timeout (at least one of the primary kind, else RuntimeError naming what is missing)."""
        deadline = time.monotonic() + max(self.cc.clock.wall_s(timeout_s), 5.0)
        while True:
            have = {k: usable(k) for k in want}
            synced = all("clock_synced" in s.extra for ss in have.values() for s in ss)
            if synced and all(len(have[k]) >= n for k, n in want.items()):
                return have
            if time.monotonic() > deadline:
                if not have[primary]:
                    raise RuntimeError(
                        f"no {primary.value.upper()} reported a position within {timeout_s:g} s"
                    )
                log.warning(
                    "%s: starting with %s",
                    self.kind,
                    ", ".join(f"{len(have[k])}/{n} {k.value.upper()}s" for k, n in want.items()),
                )
                return have
            await asyncio.sleep(0.05)

    def velocity_setpoint(self, vid: VehicleId, vel_ned_m_s: Sequence[float]) -> None:
        """Stream a velocity setpoint (local NED) to a vehicle, unless the operator has it."""
        if vid in self.released:
            return
        vn, ve, vd = (float(x) for x in vel_ned_m_s)

        def factory() -> MAVLinkMessage:
            t_ms = int(self.cc.clock.now_s() * 1000) & 0xFFFFFFFF
            return mav.MAVLink_set_position_target_local_ned_message(
                t_ms, vid.sysid, 1, mav.MAV_FRAME_LOCAL_NED, VELOCITY_MASK,
                0.0, 0.0, 0.0, vn, ve, vd, 0.0, 0.0, 0.0, 0.0, 0.0,
            )  # fmt: skip

        self.cc.setpoints.set(vid, factory)

    def send(self, vid: VehicleId, msg: MAVLinkMessage, copies: int = 1) -> bool:
        """Send a message to a vehicle the program still commands (copies for lossy links)."""
        if vid in self.released:
            return False
        return any([self.cc.send(vid, msg) for _ in range(copies)])

    # -- lifecycle -------------------------------------------------------------------------------
    async def run(self) -> str:
        """Take the fleet, fly until the scenario's duration, return why it completed."""
        try:
            self.vehicles = await self._take_fleet()
            with contextlib.suppress(TimeoutError):  # rates already requested; don't block
                await asyncio.wait_for(self.cc.wait_configured(self.vehicles), 10.0)
            await self._start_planner()  # spawn + imports take seconds: not on mission time
            if self._recovery is not None:
                await self._replay_recovery(self._recovery)
                self.clock.recover(self._recovery, self.vehicles)
            else:
                self.clock.start(self.vehicles)
            self.cc.safety.reset()  # the mission's own separation record starts now
            await self._prepare()
            await self._engage()
            self.keeper = OffboardKeeper(self.cc, self.commanded, self._resumed)
            loops = [("offboard", self.keeper.run()), *self._loops()]
            self._tasks = [self.cc.spawn(c, f"{self.kind}-{name}") for name, c in loops]
            await self._supervise()
            return await self._finish()
        finally:
            await self._stop()

    async def _engage(self) -> None:
        ids = self.commanded()
        results = await self.cc.commander.arm(ids)
        if self.clock.paused:  # recovered while paused: hold until resumed
            self._resumed.clear()
            results += await self.cc.commander.hold(ids)
        else:
            results += await self.cc.commander.set_mode(ids, "OFFBOARD")
        failed = [r for r in results if not r.ok]
        if failed:
            log.warning(
                "%s setup: %s",
                self.kind,
                ", ".join(f"{r.vehicle} {r.command} {r.result}" for r in failed),
            )

    async def _supervise(self) -> None:
        duration = self.scenario.duration_s
        while self.mission_time() < duration:
            step = min(self.supervise_period_s, duration - self.mission_time())
            await self.cc.clock.sleep(step + 1e-3)
            for t in self._tasks:
                if t.done() and not t.cancelled() and t.exception() is not None:
                    raise t.exception()  # type: ignore[misc]  # checked not None just above

    async def _stop(self) -> None:
        """Cancel the loops, stop the planner, stop listening. Idempotent, never raises."""
        if self._stopped:
            return
        self._stopped = True
        tasks, self._tasks = self._tasks, []
        for t in tasks:
            t.cancel()
        for t in tasks:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await t
        for step in (self._close_planner, self.clock.close, *self._untaps):
            try:
                step()
            except Exception:
                log.exception("%s: shutdown step failed", self.kind)
        self._untaps.clear()

    async def pause(self) -> None:
        """Stop planning; the vehicles hold; mission time stops."""
        self._resumed.clear()
        self.clock.pause()
        await self.safe_hold()

    async def resume(self) -> None:
        """Plan again from where the fleet is; back to OFFBOARD."""
        self.clock.resume()
        await self._replan()
        await self.cc.commander.set_mode(
            [v for v in self._holdable() if v not in self.released], "OFFBOARD"
        )
        self._resumed.set()

    async def abort(self) -> None:
        """Stop everything and leave the vehicles holding (works in any state)."""
        self._resumed.clear()
        await self._stop()
        await self.safe_hold()

    async def safe_hold(self) -> None:
        """Stop streaming setpoints to the program's vehicles and command them to hold.
        Never raises: this is what runs when something else already went wrong."""
        try:
            ids = self._holdable()
            for vid in {*ids, *self.vehicles}:
                self.cc.setpoints.clear(vid)
            if ids:
                results = await self.cc.commander.hold(ids)
                bad = [r for r in results if not r.ok]
                if bad:
                    log.warning(
                        "%s: hold not acknowledged by %s",
                        self.kind,
                        ", ".join(f"{r.vehicle} ({r.result})" for r in bad),
                    )
        except Exception:
            log.exception("%s: safe hold failed", self.kind)

    def release(self, vids: Iterable[VehicleId]) -> list[VehicleId]:
        """The operator takes these vehicles back: no more setpoints or OFFBOARD from here."""
        taken = [v for v in vids if v not in self.released]
        for vid in taken:
            self.released.add(vid)
            self.cc.setpoints.clear(vid)
        if taken:
            log.warning("%s: operator took %s", self.kind, ", ".join(map(str, taken)))
        return taken

    # -- views (defaults: nothing to show) ---------------------------------------------------------
    def layers(self) -> dict[str, Any]:
        """Map layers by name."""
        return {}

    def detections(self) -> list[DetectionPayload]:
        """What the mission believes it found."""
        return []

    def overlay(self) -> OverlayPayload:
        """Extra geometry for the map."""
        return {}

    @abstractmethod
    def metrics(self) -> MetricsPayload:
        """{'summary': {...}, 'series': {...}} so far."""

    @abstractmethod
    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series) for results.json, in the direct engine's layout; the summary
        includes the telemetry-based separation record (`telemetry_safety_*`)."""

    def safety_summary(self) -> dict[str, Any]:
        """How close the program's vehicles came, as the control center saw it."""
        return self.cc.safety.summary()

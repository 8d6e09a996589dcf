"""The control center's link side: UDP links, ingest, fleet store, liveness, commander.

One asyncio process. Link L listens on (host, port + L); vehicles are keyed by (link, sysid).
The control center sends a 1 Hz GCS heartbeat to every known vehicle (their GCS-loss failsafe
depends on it), marks vehicles lost after `heartbeat_timeout_s` without one, and on discovery
asks each vehicle for its identity, home and the telemetry rates it needs.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
from collections.abc import Callable, Coroutine
from dataclasses import dataclass
from typing import Any, TypeVar

from gcs.clock import SimClock
from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState
from gcs.link.codec import MAVLinkMessage, load_or_create_key
from gcs.link.dialect import swarmgcs as mav
from gcs.link.peers import PeerCodecs
from gcs.link.transport import Address, UdpTransport
from gcs.services.commander import Commander
from gcs.services.fleet_store import FleetEvent, FleetStore
from gcs.services.ingest import Ingest
from gcs.services.safety_monitor import LiveSafetyMonitor
from gcs.services.setpoints import SetpointStreams
from gcs.services.timesync import TimeSync

log = logging.getLogger(__name__)
T = TypeVar("T")

GCS_SYSID = 255
GCS_COMPID = mav.MAV_COMP_ID_MISSIONPLANNER
VEHICLES_PER_LINK = 250


def links_needed(vehicle_count: int) -> int:
    """Links (listening ports) a fleet needs: sysids are one byte, 250 vehicles per link."""
    return max(1, math.ceil(vehicle_count / VEHICLES_PER_LINK))


@dataclass(frozen=True, slots=True)
class TelemetryRequest:
    """A message the control center asks every vehicle to stream, and at what rate."""

    msg_id: int
    rate_hz: float


class ControlCenter:
    """Links + store + ingest + commander + liveness: everything that talks to the fleet."""

    def __init__(
        self,
        scenario: Scenario,
        listen: Address | None = None,
        links: int | None = None,
        clock: SimClock | None = None,
        telemetry_hz: float | None = None,
        passive: bool = False,
    ) -> None:
        self.scenario = scenario
        # passive: only listen (replay, monitoring): no heartbeats, requests or time sync
        self.passive = passive
        host = listen[0] if listen else scenario.link.gcs_host
        port = listen[1] if listen else scenario.link.gcs_port
        self.listen: Address = (host, port)
        self.n_links = links if links is not None else links_needed(scenario.vehicle_count)
        self.clock = clock or SimClock(scenario.time_scale)
        self.heartbeat_timeout_s = scenario.link.heartbeat_timeout_s
        self.store = FleetStore()
        self.ingest = Ingest(self.store, self.clock)
        key = None
        if scenario.link.signing.enabled:
            key = load_or_create_key(scenario.link.signing.key_file)
        allow = (lambda _mav, _msgid: True) if scenario.link.signing.allow_unsigned else None
        self.peers = [
            PeerCodecs(GCS_SYSID, GCS_COMPID, signing_key=key, allow_unsigned=allow)
            for _ in range(self.n_links)
        ]
        self.transports: list[UdpTransport] = []
        self.commander = Commander(self, self.ingest, self.clock)
        self.setpoints = SetpointStreams(self, self.clock)
        self.timesync = TimeSync(self.store, self.ingest, self, self.clock)
        self.safety = LiveSafetyMonitor(self.store, self.clock, scenario)
        rate = telemetry_hz if telemetry_hz is not None else scenario.sim.telemetry_hz
        self.telemetry_requests = [
            TelemetryRequest(mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED, rate),
            TelemetryRequest(mav.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, rate),
            TelemetryRequest(mav.MAVLINK_MSG_ID_ATTITUDE, rate),
        ]
        self._tasks: list[asyncio.Task] = []
        self._bg: set[asyncio.Task] = set()
        self.store.on_event(self._on_event)
        self.on_discovered: list[Callable[[VehicleId], object]] = []
        self._configured: dict[VehicleId, asyncio.Event] = {}
        # (link, datagram, outgoing) for every datagram in and out: the .tlog recorder
        self.raw_listeners: list[Callable[[int, bytes, bool], None]] = []

    # -- lifecycle -----------------------------------------------------------------------------
    async def start(self) -> ControlCenter:
        """Bind every link and start the periodic tasks."""
        host, port = self.listen
        for link in range(self.n_links):
            t = UdpTransport(link, self._on_datagram)
            await t.open(host, 0 if port == 0 else port + link)
            self.transports.append(t)
        loop = asyncio.get_running_loop()
        self._tasks = [loop.create_task(self._liveness_loop(), name="gcs-liveness")]
        self.safety.start()
        if not self.passive:
            self._tasks.append(loop.create_task(self._heartbeat_loop(), name="gcs-heartbeat"))
            self.setpoints.start()
            self.timesync.start()
        log.info(
            "control center listening on %s (%d link%s), time scale %g",
            ", ".join(f"{h}:{p}" for h, p in self.addresses),
            self.n_links,
            "" if self.n_links == 1 else "s",
            self.clock.time_scale,
        )
        return self

    async def stop(self) -> None:
        """Cancel tasks and close sockets."""
        await self.setpoints.stop()
        await self.timesync.stop()
        await self.safety.stop()
        for task in [*self._tasks, *self._bg]:
            task.cancel()
        for task in [*self._tasks, *self._bg]:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await task
        self._tasks.clear()
        self._bg.clear()
        for t in self.transports:
            t.close()
        self.transports.clear()

    async def __aenter__(self) -> ControlCenter:
        return await self.start()

    async def __aexit__(self, *exc: object) -> None:
        await self.stop()

    @property
    def addresses(self) -> list[Address]:
        """Bound (host, port) of each link."""
        return [t.local_address for t in self.transports]

    # -- wire ----------------------------------------------------------------------------------
    def _on_datagram(self, link_id: int, data: bytes, addr: Address) -> None:
        for listener in self.raw_listeners:
            listener(link_id, data, False)
        for msg in self.peers[link_id].decode(data, addr):
            self.ingest.handle(link_id, addr, msg)

    def address_of(self, vid: VehicleId) -> Address | None:
        """Where a vehicle's heartbeats come from."""
        rec = self.store.record(vid)
        if rec is None or not rec.peer:
            return None
        host, _, port = rec.peer.rpartition(":")
        return host, int(port)

    def vehicle_now(self, vid: VehicleId, at_s: float | None = None) -> float | None:
        """A vehicle's clock now (or at our time at_s), from the time-sync offset estimate."""
        now = self.clock.now_s() if at_s is None else at_s
        off = self.timesync.offset_at(vid, now)
        return None if off is None else now - off

    def send(self, vid: VehicleId, msg: MAVLinkMessage) -> bool:
        """Encode for the vehicle's peer codec and send; False if it is unknown."""
        addr = self.address_of(vid)
        if addr is None or vid.link >= len(self.transports):
            return False
        data = self.peers[vid.link].pack(msg, addr)
        self.transports[vid.link].send(data, addr)
        for listener in self.raw_listeners:
            listener(vid.link, data, True)
        return True

    def spawn(self, coro: Coroutine[Any, Any, T], name: str) -> asyncio.Task[T]:
        """Run a background coroutine owned by the control center (cancelled at stop)."""
        task = asyncio.get_running_loop().create_task(coro, name=name)
        self._bg.add(task)
        task.add_done_callback(self._bg.discard)
        return task

    # -- periodic ------------------------------------------------------------------------------
    async def _heartbeat_loop(self) -> None:
        hb = mav.MAVLink_heartbeat_message(
            mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, mav.MAV_STATE_ACTIVE, 3
        )
        while True:
            for vid, rec in list(self.store.records.items()):
                if rec.link_state == LinkState.CONNECTED:
                    self.send(vid, hb)
            await self.clock.sleep(1.0)

    async def _liveness_loop(self) -> None:
        while True:
            now = self.clock.now_s()
            changed = False
            for vid, rec in self.store.records.items():
                if (
                    rec.link_state == LinkState.CONNECTED
                    and now - rec.last_heartbeat_s > self.heartbeat_timeout_s
                ):
                    rec.link_state = LinkState.LOST
                    rec.lost_count += 1
                    changed = True
                    self.store.emit(
                        FleetEvent(
                            now, "lost", vid, f"no heartbeat for {now - rec.last_heartbeat_s:.1f} s"
                        )
                    )
            if changed:
                self.store.touch()
            await self.clock.sleep(0.1)

    def _on_event(self, ev: FleetEvent) -> None:
        level = (
            logging.WARNING if ev.kind in ("lost", "duplicate_sysid", "rebooted") else logging.INFO
        )
        log.log(level, "%s %s %s", ev.kind, ev.vehicle, ev.detail)
        if ev.kind in ("discovered", "rebooted") and ev.vehicle is not None and not self.passive:
            self.timesync.forget(ev.vehicle)
            self.spawn(self._configure(ev.vehicle), f"configure-{ev.vehicle}")
            for cb in self.on_discovered:
                cb(ev.vehicle)

    def _configured_event(self, vid: VehicleId) -> asyncio.Event:
        ev = self._configured.get(vid)
        if ev is None:
            ev = self._configured[vid] = asyncio.Event()
        return ev

    async def wait_configured(self, vids: list[VehicleId] | None = None) -> None:
        """Until the discovery requests (identity, home, telemetry rates) of vids are done."""
        for vid in vids if vids is not None else list(self.store.records):
            await self._configured_event(vid).wait()

    async def _configure(self, vid: VehicleId) -> None:
        """Identity, home, and telemetry rates for a newly discovered vehicle."""
        ev = self._configured_event(vid)
        ev.clear()
        try:
            await self.commander.request_message([vid], mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
            await self.commander.request_message([vid], mav.MAVLINK_MSG_ID_HOME_POSITION)
            for req in self.telemetry_requests:
                await self.commander.set_message_interval([vid], req.msg_id, req.rate_hz)
        finally:
            ev.set()

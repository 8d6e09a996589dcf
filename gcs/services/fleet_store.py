"""Fleet store: the latest state of every vehicle, updated by ingest, read as frozen snapshots.

Ingest writes into mutable per-vehicle records (the hot path: tens of thousands of messages per
second must not allocate a snapshot each); readers get immutable `VehicleState`s, built once per
store version and cached. Subscribers are woken on change and always see the newest snapshot,
never a backlog (a slow reader skips versions instead of queueing them).
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState, VehicleKind, VehicleState

log = logging.getLogger(__name__)

_STATE_FIELDS = tuple(f.name for f in dataclasses.fields(VehicleState))


class VehicleRecord:
    """Mutable twin of VehicleState (same field names) owned by the store.

    Its slots come from VehicleState's fields, so a field added there and not initialized here
    (or the reverse) fails at the first record, not silently.
    """

    __slots__ = (*_STATE_FIELDS, "addresses", "time_boot_ms_last")

    def __init__(self, vid: VehicleId) -> None:
        self.id = vid
        self.kind = VehicleKind.OTHER
        self.mav_type = 0
        self.autopilot = 0
        self.mode = "UNKNOWN"
        self.custom_mode = 0
        self.armed = False
        self.system_status = 0
        self.link_state = LinkState.CONNECTED
        self.last_heartbeat_s = 0.0
        self.time_boot_s: float | None = None
        self.pos_ned_m: tuple[float, float, float] | None = None
        self.vel_ned_m_s: tuple[float, float, float] | None = None
        self.pos_time_s: float | None = None
        self.pos_received_s: float | None = None
        self.lat_deg: float | None = None
        self.lon_deg: float | None = None
        self.alt_m: float | None = None
        self.heading_deg: float | None = None
        self.attitude_rpy_rad: tuple[float, float, float] | None = None
        self.battery_remaining_pct: int | None = None
        self.voltage_v: float | None = None
        self.landed_state: int | None = None
        self.home_lat_deg: float | None = None
        self.home_lon_deg: float | None = None
        self.home_alt_m: float | None = None
        self.clock_offset_s: float | None = None
        self.uid: int | None = None
        self.duplicate = False
        self.peer = ""
        self.messages = 0
        self.lost_count = 0
        self.extra: dict[str, float] = {}
        self.addresses: dict[tuple[str, int], float] = {}
        self.time_boot_ms_last = -1

    def freeze(self) -> VehicleState:
        """An immutable copy."""
        values = {name: getattr(self, name) for name in _STATE_FIELDS}
        values["extra"] = dict(self.extra)
        return VehicleState(**values)


@dataclass(frozen=True, slots=True)
class FleetEvent:
    """Something worth telling an operator: discovered, lost, found, duplicate, rebooted, text."""

    t_s: float
    kind: str
    vehicle: VehicleId | None
    detail: str = ""


class FleetStore:
    """All vehicles of all links; the only place fleet state lives."""

    def __init__(self, max_events: int = 1000) -> None:
        self.records: dict[VehicleId, VehicleRecord] = {}
        self.version = 0
        self._snap_version = -1
        self._snap: dict[VehicleId, VehicleState] = {}
        self.events: deque[FleetEvent] = deque(maxlen=max_events)
        self._event_listeners: list[Callable[[FleetEvent], Any]] = []
        self._changed = asyncio.Event()

    # -- writers (ingest, liveness) --------------------------------------------------------
    def record(self, vid: VehicleId) -> VehicleRecord | None:
        """The mutable record, or None if the vehicle was never discovered."""
        return self.records.get(vid)

    def add(self, vid: VehicleId) -> VehicleRecord:
        """Create the record for a newly discovered vehicle."""
        rec = VehicleRecord(vid)
        self.records[vid] = rec
        self.touch()
        return rec

    def touch(self) -> None:
        """Mark the store changed (cheap: subscribers are woken, snapshots rebuilt lazily)."""
        self.version += 1
        self._changed.set()

    def emit(self, event: FleetEvent) -> None:
        """Append an event and tell listeners (recorder, API stream, logs)."""
        self.events.append(event)
        for listener in list(self._event_listeners):
            try:
                listener(event)
            except Exception:  # a broken listener must not stop ingest
                log.exception("fleet event listener failed on %s", event)

    def on_event(self, listener: Callable[[FleetEvent], Any]) -> None:
        """Register an event listener."""
        self._event_listeners.append(listener)

    def off_event(self, listener: Callable[[FleetEvent], Any]) -> None:
        """Unregister an event listener (no error if absent)."""
        if listener in self._event_listeners:
            self._event_listeners.remove(listener)

    # -- readers -----------------------------------------------------------------------------
    def snapshot(self) -> dict[VehicleId, VehicleState]:
        """Immutable states of every vehicle (cached per store version)."""
        if self._snap_version != self.version:
            self._snap = {vid: rec.freeze() for vid, rec in self.records.items()}
            self._snap_version = self.version
        return self._snap

    def state(self, vid: VehicleId) -> VehicleState | None:
        """One vehicle's snapshot."""
        return self.snapshot().get(vid)

    def of_kind(self, kind: VehicleKind, connected_only: bool = True) -> list[VehicleState]:
        """Vehicles of one kind in sysid order (lost ones dropped unless asked)."""
        out = [
            s
            for s in self.snapshot().values()
            if s.kind == kind and (not connected_only or s.link_state == LinkState.CONNECTED)
        ]
        return sorted(out, key=lambda s: (s.id.link, s.id.sysid))

    async def wait_changed(self, after_version: int) -> int:
        """Wait until the store version exceeds after_version; returns the new version."""
        while self.version <= after_version:
            self._changed.clear()
            await self._changed.wait()
        return self.version

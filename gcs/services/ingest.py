"""Ingest: every decoded MAVLink message goes through one explicit name -> handler table.

Handlers update the fleet store's records in place; mission services and the commander get the
messages they care about through taps. Types we deliberately ignore are listed, not forgotten,
and everything else is counted so a new message type shows up in the stats.
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from collections.abc import Callable

from gcs.clock import SimClock
from gcs.domain import px4_modes
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState, VehicleKind
from gcs.link.codec import Received
from gcs.link.dialect import swarmgcs as mav
from gcs.link.transport import Address
from gcs.services.fleet_store import FleetEvent, FleetStore, VehicleRecord

Tap = Callable[[VehicleId, Received], None]

UAV_TYPES = frozenset(
    {
        mav.MAV_TYPE_FIXED_WING,
        mav.MAV_TYPE_QUADROTOR,
        mav.MAV_TYPE_HEXAROTOR,
        mav.MAV_TYPE_OCTOROTOR,
        mav.MAV_TYPE_VTOL_QUADROTOR,
        mav.MAV_TYPE_VTOL_TILTROTOR,
        mav.MAV_TYPE_HELICOPTER,
    }
)
UGV_TYPES = frozenset({mav.MAV_TYPE_GROUND_ROVER, mav.MAV_TYPE_SURFACE_BOAT})
NOT_VEHICLES = frozenset(
    {mav.MAV_TYPE_GCS, mav.MAV_TYPE_ONBOARD_CONTROLLER, mav.MAV_TYPE_GIMBAL, mav.MAV_TYPE_ADSB}
)
REBOOT_JUMP_MS = 1000  # time_boot_ms going back by more than this means the vehicle rebooted

# Received and deliberately not stored in the fleet state (they may still be tapped).
IGNORED = frozenset(
    {
        "VFR_HUD",
        "MISSION_CURRENT",
        "MISSION_ITEM_REACHED",
        "MISSION_COUNT",
        "MISSION_ITEM_INT",
        "MISSION_REQUEST_INT",
        "MISSION_REQUEST",
        "MISSION_ACK",
        "PARAM_VALUE",
        "POSITION_TARGET_LOCAL_NED",
        "POSITION_TARGET_GLOBAL_INT",
        "SWARM_SEQUENCE_STATUS",
        "SWARM_SEARCH_OBS",
        "COMMAND_ACK",
        "TIMESYNC",
        "FILE_TRANSFER_PROTOCOL",
        "SYSTEM_TIME",
        "RADIO_STATUS",
    }
)


class Ingest:
    """Routes decoded messages into the store and to taps; owns discovery and reboot detection."""

    def __init__(self, store: FleetStore, clock: SimClock) -> None:
        self.store = store
        self.clock = clock
        self.taps: dict[str, list[Tap]] = defaultdict(list)
        self.unhandled: Counter[str] = Counter()
        self._vids: dict[int, VehicleId] = {}  # (link << 8 | sysid) -> id, built once
        self.from_unknown = 0
        self._handlers: dict[str, Callable[[VehicleRecord, Received, float], None]] = {
            "HEARTBEAT": self._heartbeat,
            "LOCAL_POSITION_NED": self._local_position,
            "GLOBAL_POSITION_INT": self._global_position,
            "ATTITUDE": self._attitude,
            "SYS_STATUS": self._sys_status,
            "EXTENDED_SYS_STATE": self._extended_sys_state,
            "HOME_POSITION": self._home_position,
            "AUTOPILOT_VERSION": self._autopilot_version,
            "STATUSTEXT": self._statustext,
        }

    def tap(self, msg_type: str, callback: Tap) -> Callable[[], None]:
        """Receive every message of a type (after the store is updated); returns an untap."""
        self.taps[msg_type].append(callback)
        return lambda: self.taps[msg_type].remove(callback)

    def handle(self, link_id: int, addr: Address, msg: Received) -> None:
        """The hot path: one decoded message from addr on link_id."""
        hdr = msg._header
        key = (link_id << 8) | hdr.srcSystem
        vid = self._vids.get(key)
        if vid is None:
            vid = self._vids[key] = VehicleId(link_id, hdr.srcSystem)
        mtype = msg._type
        now = self.clock.now_s()
        rec = self.store.records.get(vid)
        if rec is None:
            if mtype != "HEARTBEAT" or hdr.srcComponent != 1 or msg.type in NOT_VEHICLES:
                self.from_unknown += 1
                self._tap(mtype, vid, msg)
                return
            rec = self.store.add(vid)
            rec.peer = f"{addr[0]}:{addr[1]}"
            rec.last_heartbeat_s = now
            self.store.emit(FleetEvent(now, "discovered", vid, rec.peer))
        rec.messages += 1
        handler = self._handlers.get(mtype)
        if handler is not None:
            if mtype == "HEARTBEAT":
                if hdr.srcComponent != 1 or msg.type in NOT_VEHICLES:
                    return  # a companion or a GCS sharing the sysid: not the autopilot
                self._note_address(rec, addr, now)
            handler(rec, msg, now)
        elif mtype not in IGNORED:
            self.unhandled[mtype] += 1
        self.store.touch()
        taps = self.taps.get(mtype)
        if taps:
            for cb in list(taps):
                cb(vid, msg)

    def _tap(self, mtype: str, vid: VehicleId, msg: Received) -> None:
        taps = self.taps.get(mtype)
        if taps:
            for cb in list(taps):
                cb(vid, msg)

    # -- handlers ------------------------------------------------------------------------------
    def _note_address(self, rec: VehicleRecord, addr: Address, now: float) -> None:
        rec.addresses[addr] = now
        peer = f"{addr[0]}:{addr[1]}"
        if len(rec.addresses) > 1:
            horizon = now - 3.5
            for a, seen in list(rec.addresses.items()):
                if seen < horizon:
                    del rec.addresses[a]
            dup = len(rec.addresses) > 1
            if dup and not rec.duplicate:
                others = ", ".join(f"{a[0]}:{a[1]}" for a in rec.addresses)
                self.store.emit(FleetEvent(now, "duplicate_sysid", rec.id, others))
            rec.duplicate = dup
        if not rec.duplicate:
            rec.peer = peer

    def _heartbeat(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.mav_type = m.type
        rec.kind = (
            VehicleKind.UAV
            if m.type in UAV_TYPES
            else VehicleKind.UGV
            if m.type in UGV_TYPES
            else VehicleKind.OTHER
        )
        rec.autopilot = m.autopilot
        rec.armed = bool(m.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        rec.custom_mode = m.custom_mode
        rec.mode = px4_modes.mode_name(m.custom_mode)
        rec.system_status = m.system_status
        rec.last_heartbeat_s = now
        if rec.link_state != LinkState.CONNECTED:
            rec.link_state = LinkState.CONNECTED
            self.store.emit(FleetEvent(now, "found", rec.id, rec.peer))

    def _vehicle_time(self, rec: VehicleRecord, time_boot_ms: int, now: float) -> None:
        last = rec.time_boot_ms_last
        if last >= 0 and time_boot_ms + REBOOT_JUMP_MS < last:
            self.store.emit(
                FleetEvent(now, "rebooted", rec.id, f"time_boot_ms {last} -> {time_boot_ms}")
            )
            rec.clock_offset_s = None
            rec.extra.pop("clock_synced", None)
        rec.time_boot_ms_last = time_boot_ms
        t = time_boot_ms / 1000.0
        rec.time_boot_s = t
        # offset = control-center time - vehicle time; the minimum over samples removes jitter
        # (it keeps the smallest one-way delay in it; TIMESYNC refines it when available).
        if "clock_synced" not in rec.extra:
            off = now - t
            if rec.clock_offset_s is None or off < rec.clock_offset_s:
                rec.clock_offset_s = off

    def _local_position(self, rec: VehicleRecord, m: Received, now: float) -> None:
        vals = (m.x, m.y, m.z, m.vx, m.vy, m.vz)
        if not all(map(math.isfinite, vals)):
            self.unhandled["LOCAL_POSITION_NED(non-finite)"] += 1
            return
        self._vehicle_time(rec, m.time_boot_ms, now)
        rec.pos_ned_m = (m.x, m.y, m.z)
        rec.vel_ned_m_s = (m.vx, m.vy, m.vz)
        rec.pos_time_s = m.time_boot_ms / 1000.0
        rec.pos_received_s = now

    def _global_position(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.lat_deg = m.lat * 1e-7
        rec.lon_deg = m.lon * 1e-7
        rec.alt_m = m.alt * 1e-3
        if m.hdg != 65535:
            rec.heading_deg = m.hdg / 100.0

    def _attitude(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.attitude_rpy_rad = (m.roll, m.pitch, m.yaw)

    def _sys_status(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.battery_remaining_pct = m.battery_remaining if m.battery_remaining >= 0 else None
        rec.voltage_v = m.voltage_battery / 1000.0 if m.voltage_battery != 65535 else None

    def _extended_sys_state(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.landed_state = m.landed_state

    def _home_position(self, rec: VehicleRecord, m: Received, now: float) -> None:
        rec.home_lat_deg = m.latitude * 1e-7
        rec.home_lon_deg = m.longitude * 1e-7
        rec.home_alt_m = m.altitude * 1e-3

    def _autopilot_version(self, rec: VehicleRecord, m: Received, now: float) -> None:
        if rec.uid is not None and m.uid and m.uid != rec.uid:
            self.store.emit(
                FleetEvent(now, "duplicate_sysid", rec.id, f"uid {rec.uid:#x} and {m.uid:#x}")
            )
            rec.duplicate = True
        rec.uid = m.uid or rec.uid

    def _statustext(self, rec: VehicleRecord, m: Received, now: float) -> None:
        text = m.text.decode("utf-8", "replace") if isinstance(m.text, bytes) else str(m.text)
        self.store.emit(FleetEvent(now, "statustext", rec.id, text.rstrip("\x00")))

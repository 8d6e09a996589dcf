"""COMMAND_LONG / COMMAND_INT (and SET_MODE) for one vehicle: validate, call the fleet, ACK.

Every command gets exactly one COMMAND_ACK, then a STATUSTEXT with the reason if there is one,
then any reply the command asked for (MESSAGE_INTERVAL, a requested message), in that order.
Arguments are checked here (NaN, range, frame); what a vehicle kind can do at all is the
fleet's answer (`FleetBase.unsupported`), asked before the arguments so a rover answers
UNSUPPORTED whatever it was sent. `execute` runs a command without the ACK, for tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from gcs.domain import px4_modes as px4
from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.base import (
    ACCEPTED,
    DENIED,
    FORCE_MAGIC,
    MISSION,
    RTL,
    UNSUPPORTED,
    Capability,
    FleetBase,
)
from vehicles_sim.link.context import Address, EndpointCounters, Outbox, finite
from vehicles_sim.link.telemetry import KindTelemetry

Params = tuple[float, float, float, float, float, float, float]
Reply = Callable[[], None]
Result = tuple[int, str, Reply | None]  # MAV_RESULT, reason for a STATUSTEXT, reply after ACK
Handler = Callable[[Params, int | None, Any, Address], Result]
RELATIVE_ALT_FRAMES = (
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
)


class CommandHandlers:
    """The commands vehicle row `i` of `fleet` implements; anything else is UNSUPPORTED."""

    def __init__(
        self,
        fleet: FleetBase,
        i: int,
        origin: GeoOrigin,
        telemetry: KindTelemetry,
        out: Outbox,
        counters: EndpointCounters,
    ) -> None:
        self.fleet = fleet
        self.i = i
        self.origin = origin
        self.telemetry = telemetry
        self.out = out
        self.counters = counters
        self.table: dict[int, Handler] = {
            mavlink.MAV_CMD_COMPONENT_ARM_DISARM: self.arm,
            mavlink.MAV_CMD_NAV_TAKEOFF: self.takeoff,
            mavlink.MAV_CMD_NAV_LAND: self.land,
            mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH: self.rtl,
            mavlink.MAV_CMD_DO_SET_MODE: self.set_mode,
            mavlink.MAV_CMD_SET_MESSAGE_INTERVAL: self.message_interval,
            mavlink.MAV_CMD_GET_MESSAGE_INTERVAL: self.get_interval,
            mavlink.MAV_CMD_REQUEST_MESSAGE: self.request_message,
            mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self.capabilities,
            mavlink.MAV_CMD_GET_HOME_POSITION: self.get_home,
            mavlink.MAV_CMD_DO_SET_HOME: self.set_home,
            mavlink.MAV_CMD_DO_CHANGE_SPEED: self.change_speed,
            mavlink.MAV_CMD_DO_REPOSITION: self.reposition,
            mavlink.MAV_CMD_MISSION_START: self.mission_start,
            mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: self.mission_current,
        }

    # ---- messages --------------------------------------------------------------------------------
    def on_command_long(self, msg: Any, addr: Address) -> None:
        """COMMAND_LONG: altitudes AMSL, latitudes in degrees."""
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        self._command(msg, addr, p, None)

    def on_command_int(self, msg: Any, addr: Address) -> None:
        """COMMAND_INT: x/y in degE7, altitude by `frame`."""
        p = (msg.param1, msg.param2, msg.param3, msg.param4, float(msg.x), float(msg.y), msg.z)
        self._command(msg, addr, p, int(msg.frame))

    def on_set_mode(self, msg: Any, addr: Address) -> None:
        """SET_MODE (deprecated, still sent by MAVProxy): no ACK, a STATUSTEXT if refused."""
        if msg.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            result, reason = self.fleet.set_mode(self.i, int(msg.custom_mode))
            if result != ACCEPTED:
                self.out.text(f"mode change denied: {reason}", mavlink.MAV_SEVERITY_WARNING, addr)

    def execute(
        self, command: int, p: Params, frame: int | None, msg: Any, addr: Address
    ) -> Result:
        """Run one command without acknowledging it."""
        handler = self.table.get(command)
        if handler is None:
            return UNSUPPORTED, "", None
        return handler(p, frame, msg, addr)

    def _command(self, msg: Any, addr: Address, p: Params, frame: int | None) -> None:
        self.counters.commands += 1
        result, reason, after = self.execute(msg.command, p, frame, msg, addr)
        if result != ACCEPTED:
            self.counters.commands_denied += 1
        ack = mavlink.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        self.out.send(self.out.pack(ack), addr)
        if reason:
            self.out.text(reason, mavlink.MAV_SEVERITY_WARNING, addr)
        if after is not None:
            after()

    # ---- coordinates -----------------------------------------------------------------------------
    def _alt_rel(self, value: float, frame: int | None) -> float:
        """A command's altitude as metres above home (COMMAND_LONG altitudes are AMSL)."""
        if frame is not None and frame in RELATIVE_ALT_FRAMES:
            return value
        return value - self.origin.alt_m

    def _latlon_to_ne(self, lat: float, lon: float, is_int: bool) -> tuple[float, float]:
        scale = 1e-7 if is_int else 1.0
        n, e, _ = self.origin.geodetic_to_ned(lat * scale, lon * scale, 0.0)
        return n, e

    @staticmethod
    def _lat_ok(lat: float, frame: int | None) -> bool:
        return abs(lat) <= (9e8 if frame is not None else 90.0)

    def _send_stream(self, msgid: int, addr: Address) -> Reply:
        return lambda: self.out.send(self.telemetry.pack_one(self.i, msgid), addr)

    # ---- the commands ----------------------------------------------------------------------------
    def arm(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """COMPONENT_ARM_DISARM: param1 0/1, param2 FORCE_MAGIC overrides the refusals."""
        if not finite(p[0]) or p[0] not in (0.0, 1.0):
            return DENIED, f"arm param1 {p[0]} must be 0 or 1", None
        result, reason = self.fleet.arm(self.i, p[0] == 1.0, force=p[1] == FORCE_MAGIC)
        return result, (f"arming denied: {reason}" if reason else ""), None

    def takeoff(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """NAV_TAKEOFF: param7 altitude (NaN or 0: the default)."""
        why = self.fleet.unsupported(Capability.TAKEOFF)
        if why:
            return UNSUPPORTED, why, None
        if math.isinf(p[6]):
            return DENIED, "takeoff altitude not finite", None
        alt = None if (math.isnan(p[6]) or p[6] == 0.0) else self._alt_rel(p[6], frame)
        result, reason = self.fleet.takeoff(self.i, alt)
        return result, (f"takeoff denied: {reason}" if reason else ""), None

    def land(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """NAV_LAND: param5/6 the point (0, 0 or NaN: home)."""
        why = self.fleet.unsupported(Capability.LAND)
        if why:
            return UNSUPPORTED, why, None
        lat, lon = p[4], p[5]
        point = None
        if finite(lat, lon) and (lat != 0.0 or lon != 0.0):
            if not self._lat_ok(lat, frame):
                return DENIED, "land latitude out of range", None
            point = self._latlon_to_ne(lat, lon, frame is not None)
        result, reason = self.fleet.land(self.i, point)
        return result, reason, None

    def rtl(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """NAV_RETURN_TO_LAUNCH: mode RTL."""
        result, reason = self.fleet.set_mode(self.i, RTL)
        return result, reason, None

    def set_mode(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """DO_SET_MODE with a PX4 custom main (and AUTO sub) mode."""
        base, main = p[0], p[1]
        sub = p[2] if finite(p[2]) else 0.0
        if not finite(base, main) or not int(base) & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return DENIED, "DO_SET_MODE needs a custom mode", None
        main_i, sub_i = int(main), int(sub)
        if main_i != main or not 1 <= main_i <= 8:
            return DENIED, f"custom main mode {main} out of range", None
        if main_i == px4.Px4Main.AUTO and not 1 <= sub_i <= 9:
            return DENIED, f"auto sub mode {sub} out of range", None
        custom = px4.encode(main_i, sub_i if main_i == px4.Px4Main.AUTO else 0)
        result, reason = self.fleet.set_mode(self.i, custom)
        return result, reason, None

    def message_interval(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """SET_MESSAGE_INTERVAL: param1 message id, param2 us (-1 off, 0 default)."""
        if not finite(p[0], p[1]) or p[0] != int(p[0]) or p[1] < -1:
            return DENIED, "SET_MESSAGE_INTERVAL params out of range", None
        stream = self.telemetry.streams.get(int(p[0]))
        if stream is None:
            return UNSUPPORTED, "", None
        stream.set_interval(self.i, p[1], self.fleet.t_s)
        return ACCEPTED, "", None

    def get_interval(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """GET_MESSAGE_INTERVAL: answered with MESSAGE_INTERVAL after the ACK."""
        if not finite(p[0]):
            return DENIED, "", None
        stream = self.telemetry.streams.get(int(p[0]))
        if stream is None:
            return UNSUPPORTED, "", None
        iv = stream.interval_s[self.i]
        us = -1 if not math.isfinite(iv) else round(iv * 1e6)
        reply = mavlink.MAVLink_message_interval_message(int(p[0]), us)
        return ACCEPTED, "", lambda: self.out.send(self.out.pack(reply), addr)

    def request_message(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """REQUEST_MESSAGE: any message the vehicle streams, sent once after the ACK."""
        if not finite(p[0]) or p[0] != int(p[0]) or p[0] < 0:
            return DENIED, "REQUEST_MESSAGE id out of range", None
        msgid = int(p[0])
        if msgid not in self.telemetry.streams:
            return UNSUPPORTED, "", None
        return ACCEPTED, "", self._send_stream(msgid, addr)

    def capabilities(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """REQUEST_AUTOPILOT_CAPABILITIES: AUTOPILOT_VERSION after the ACK."""
        return ACCEPTED, "", self._send_stream(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION, addr)

    def get_home(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """GET_HOME_POSITION: HOME_POSITION after the ACK."""
        return ACCEPTED, "", self._send_stream(mavlink.MAVLINK_MSG_ID_HOME_POSITION, addr)

    def set_home(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """DO_SET_HOME: param1 1 = here, else param5/6."""
        if finite(p[0]) and p[0] == 1.0:
            self.fleet.set_home(self.i, None)
            return ACCEPTED, "", None
        if not finite(p[4], p[5]) or not self._lat_ok(p[4], frame):
            return DENIED, "home latitude/longitude invalid", None
        n, e = self._latlon_to_ne(p[4], p[5], frame is not None)
        self.fleet.set_home(self.i, np.array([n, e, 0.0]))
        return ACCEPTED, "", None

    def change_speed(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """DO_CHANGE_SPEED: param2 m/s (negative: no change)."""
        if not finite(p[1]):
            return DENIED, "speed not finite", None
        if p[1] < 0:  # -1: no change (MAVLink)
            return ACCEPTED, "", None
        result, reason = self.fleet.change_speed(self.i, p[1])
        return result, reason, None

    def reposition(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """DO_REPOSITION: param5/6 the point, param7 the altitude (NaN: keep)."""
        if not finite(p[4], p[5]) or not self._lat_ok(p[4], frame):
            return DENIED, "reposition latitude/longitude invalid", None
        ne = self._latlon_to_ne(p[4], p[5], frame is not None)
        alt = self._alt_rel(p[6], frame) if finite(p[6]) else math.nan
        result, reason = self.fleet.reposition(self.i, ne, alt)
        return result, reason, None

    def mission_start(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """MISSION_START: param1 the first item (negative: where it is), then mode MISSION."""
        if finite(p[0]) and p[0] >= 0 and not self.fleet.set_mission_current(self.i, int(p[0])):
            return DENIED, "mission item out of range", None
        result, reason = self.fleet.set_mode(self.i, MISSION)
        return result, reason, None

    def mission_current(self, p: Params, frame: int | None, msg: Any, addr: Address) -> Result:
        """DO_SET_MISSION_CURRENT: param1 the item."""
        if not finite(p[0]) or not self.fleet.set_mission_current(self.i, int(p[0])):
            return DENIED, "mission item out of range", None
        return ACCEPTED, "", None

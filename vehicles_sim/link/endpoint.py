"""One simulated MAVLink autopilot per vehicle (DESIGN.md section 3), on its own UDP socket.

Inbound: one robust-parsing codec per remote address (signing-aware); every decoded message
goes through one explicit name -> handler table (deliberately ignored types are listed);
malformed, unsigned or wrongly signed input is counted and dropped; a handler that raises is
counted, never fatal. Replies go to the address the request came from; periodic telemetry goes
to the GCS address, the API port and any other peer heard recently. Traffic from or to the GCS
address passes the netem layer; everything else is clean.
"""

from __future__ import annotations

import math
import socket
import time
from collections import OrderedDict
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from gcs.domain import px4_modes as px4
from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.autopilot.mission import MissionItem, check_item
from vehicles_sim.fleet.base import (
    ACCEPTED,
    DENIED,
    FORCE_MAGIC,
    MISSION,
    RTL,
    SP_ACC,
    SP_POS,
    SP_VEL,
    UNSUPPORTED,
    Event,
)
from vehicles_sim.link.framing import sign_frame
from vehicles_sim.netem import Netem
from vehicles_sim.params import ParamTable

if TYPE_CHECKING:
    from vehicles_sim.runner import KindRuntime, SimRunner

Address = tuple[str, int]
AUTOPILOT_COMPONENT = mavlink.MAV_COMP_ID_AUTOPILOT1
MAX_PEERS = 32
MAX_DATAGRAM = 16384
PEER_STREAM_S = 5.0
MISSION_TIMEOUT_S = 1.5
MISSION_RETRIES = 5
TEXT_INTERVAL_S = 1.0
LIMIT_POS_M, LIMIT_VEL_M_S, LIMIT_ACC_M_S2 = 1e7, 1000.0, 1000.0

IGNORED = frozenset(
    {
        "REQUEST_DATA_STREAM",
        "SYSTEM_TIME",
        "PING",
        "RADIO_STATUS",
        "MANUAL_CONTROL",
        "RC_CHANNELS_OVERRIDE",
        "SETUP_SIGNING",
        "GPS_GLOBAL_ORIGIN",
        "SET_GPS_GLOBAL_ORIGIN",
        "MISSION_ACK",
        "STATUSTEXT",
        "COMMAND_ACK",
        "PARAM_VALUE",
    }
)
LOCAL_FRAMES = {
    mavlink.MAV_FRAME_LOCAL_NED: (False, False),  # (offset from vehicle, rotate by yaw)
    mavlink.MAV_FRAME_LOCAL_OFFSET_NED: (True, False),
    mavlink.MAV_FRAME_BODY_NED: (True, True),
    mavlink.MAV_FRAME_BODY_OFFSET_NED: (True, True),
    mavlink.MAV_FRAME_BODY_FRD: (True, True),
}
GLOBAL_SP_FRAMES = {
    mavlink.MAV_FRAME_GLOBAL: False,  # True: altitude relative to home
    mavlink.MAV_FRAME_GLOBAL_INT: False,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT: True,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: True,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT: True,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: True,
}


@dataclass(slots=True)
class EndpointCounters:
    """What a vehicle has seen on its link (read by tests and the bench)."""

    rx_datagrams: int = 0
    rx_messages: int = 0
    rx_bad: int = 0
    rx_rejected: int = 0
    rx_unhandled: int = 0
    rx_not_for_me: int = 0
    rx_oversized: int = 0
    rx_handler_errors: int = 0
    setpoints_rejected: int = 0
    commands: int = 0
    commands_denied: int = 0
    tx_datagrams: int = 0
    tx_errors: int = 0

    def as_dict(self) -> dict[str, int]:
        """Plain dict copy."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _finite(*values: float) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


class VehicleEndpoint:
    """The MAVLink face of fleet row `slot.kind_index`."""

    def __init__(
        self,
        runner: SimRunner,
        kind_rt: KindRuntime,
        slot: Any,
        sock: socket.socket,
        gcs_addr: Address,
        api_addr: Address | None,
        netem_up: Netem,
        netem_down: Netem,
    ) -> None:
        self.runner = runner
        self.rt = kind_rt
        self.fleet = kind_rt.fleet
        self.slot = slot
        self.i = slot.kind_index
        self.sysid = slot.sysid
        self.sock = sock
        self.gcs_addr = gcs_addr
        self.api_addr = api_addr
        self.netem_up = netem_up
        self.netem_down = netem_down
        self.counters = EndpointCounters()
        self.key = runner.signing_key
        self.radio_off = False  # fault injection (vehicles_sim.faults)
        self.tx = new_codec(self.sysid, AUTOPILOT_COMPONENT)
        if self.key is not None:
            enable_signing(self.tx, self.key, link_id=slot.link & 0xFF)
        self.parsers: OrderedDict[Address, Any] = OrderedDict()
        self.peers_seen: dict[Address, float] = {}
        self.params = ParamTable(kind_rt.param_specs, self.fleet, self.i, self.sysid)
        self.upload: dict[str, Any] | None = None
        self.last_text: dict[str, float] = {}
        self.handlers = {
            "HEARTBEAT": self._on_heartbeat,
            "COMMAND_LONG": self._on_command_long,
            "COMMAND_INT": self._on_command_int,
            "SET_MODE": self._on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": self._on_setpoint_local,
            "SET_POSITION_TARGET_GLOBAL_INT": self._on_setpoint_global,
            "SWARM_ACCEL_SEQUENCE": self._on_accel_sequence,
            "FOLLOW_TARGET": self._on_follow_target,
            "PARAM_REQUEST_LIST": self._on_param_list,
            "PARAM_REQUEST_READ": self._on_param_read,
            "PARAM_SET": self._on_param_set,
            "MISSION_COUNT": self._on_mission_count,
            "MISSION_ITEM_INT": self._on_mission_item,
            "MISSION_ITEM": self._on_mission_item,
            "MISSION_REQUEST_LIST": self._on_mission_request_list,
            "MISSION_REQUEST_INT": self._on_mission_request,
            "MISSION_REQUEST": self._on_mission_request,
            "MISSION_CLEAR_ALL": self._on_mission_clear,
            "MISSION_SET_CURRENT": self._on_mission_set_current,
            "FILE_TRANSFER_PROTOCOL": self._on_ftp,
            "TIMESYNC": self._on_timesync,
        }
        self.commands = {
            mavlink.MAV_CMD_COMPONENT_ARM_DISARM: self._cmd_arm,
            mavlink.MAV_CMD_NAV_TAKEOFF: self._cmd_takeoff,
            mavlink.MAV_CMD_NAV_LAND: self._cmd_land,
            mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH: self._cmd_rtl,
            mavlink.MAV_CMD_DO_SET_MODE: self._cmd_set_mode,
            mavlink.MAV_CMD_SET_MESSAGE_INTERVAL: self._cmd_message_interval,
            mavlink.MAV_CMD_GET_MESSAGE_INTERVAL: self._cmd_get_interval,
            mavlink.MAV_CMD_REQUEST_MESSAGE: self._cmd_request_message,
            mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self._cmd_capabilities,
            mavlink.MAV_CMD_GET_HOME_POSITION: self._cmd_get_home,
            mavlink.MAV_CMD_DO_SET_HOME: self._cmd_set_home,
            mavlink.MAV_CMD_DO_CHANGE_SPEED: self._cmd_change_speed,
            mavlink.MAV_CMD_DO_REPOSITION: self._cmd_reposition,
            mavlink.MAV_CMD_MISSION_START: self._cmd_mission_start,
            mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: self._cmd_mission_current,
        }

    # ---- identity --------------------------------------------------------------------------------
    @property
    def local_port(self) -> int:
        """UDP port this vehicle listens on."""
        return int(self.sock.getsockname()[1])

    # ---- output ----------------------------------------------------------------------------------
    def _next_seq(self, n: int = 1) -> int:
        first = int(self.rt.seq[self.i])
        self.rt.seq[self.i] = first + n
        return first & 0xFF

    def sign(self, frame: bytes) -> bytes:
        """Sign one frame (flag already set) with this vehicle's timestamp counter."""
        assert self.key is not None
        ts = int(self.rt.sign_ts[self.i])
        self.rt.sign_ts[self.i] = ts + 1
        return sign_frame(frame, self.key, self.slot.link & 0xFF, ts)

    def pack(self, msg: Any) -> bytes:
        """pymavlink-pack one message with this vehicle's sequence (and signing state)."""
        self.tx.seq = self._next_seq()
        if self.key is not None:
            self.tx.signing.timestamp = int(self.rt.sign_ts[self.i])
            data = msg.pack(self.tx)
            self.rt.sign_ts[self.i] = self.tx.signing.timestamp
            return data
        return msg.pack(self.tx)

    def pack_stream(self, msgid: int) -> bytes:
        """One message of a stream definition for this vehicle (REQUEST_MESSAGE, events)."""
        stream = self.rt.streams[msgid]
        idx = np.array([self.i])
        cols = stream.sdef.build(self.rt.ctx, idx, self.fleet.t_s)
        frame = stream.packer.pack(
            cols, np.array([self._next_seq()]), np.array([self.sysid]), 1, self.key is not None
        )[0]
        return self.sign(frame) if self.key is not None else frame

    def send(self, data: bytes, addr: Address) -> None:
        """Send to one address; the GCS address goes through the downlink netem."""
        if self.radio_off:
            return
        if addr == self.gcs_addr and self.netem_down.active:
            delay = self.netem_down.decide()
            if delay is None:
                return
            self.runner.delay.push(self.fleet.t_s + delay, self._sendto, data, addr)
            return
        self._sendto(data, addr)

    def _sendto(self, data: bytes, addr: Address) -> None:
        try:
            self.sock.sendto(data, addr)
            self.counters.tx_datagrams += 1
        except OSError:
            self.counters.tx_errors += 1

    def destinations(self) -> list[Address]:
        """Where periodic telemetry goes."""
        out = [self.gcs_addr]
        if self.api_addr is not None:
            out.append(self.api_addr)
        if self.peers_seen:
            now = time.monotonic()
            for addr, seen in list(self.peers_seen.items()):
                if now - seen > PEER_STREAM_S:
                    del self.peers_seen[addr]
                elif addr not in out:
                    out.append(addr)
        return out

    def broadcast(self, data: bytes) -> None:
        """Send to every telemetry destination."""
        for addr in self.destinations():
            self.send(data, addr)

    def text(
        self, message: str, severity: int = mavlink.MAV_SEVERITY_INFO, addr: Address | None = None
    ) -> None:
        """STATUSTEXT, rate-limited per message text."""
        now = time.monotonic()
        if now - self.last_text.get(message, -math.inf) < TEXT_INTERVAL_S:
            return
        self.last_text[message] = now
        msg = mavlink.MAVLink_statustext_message(severity, message[:50].encode(), 0, 0)
        data = self.pack(msg)
        if addr is None:
            self.broadcast(data)
        else:
            self.send(data, addr)

    def handle_event(self, ev: Event) -> None:
        """Report a fleet event (mode/arming -> HEARTBEAT at once, mission progress, text)."""
        if ev.kind in ("mode", "armed"):
            self.broadcast(self.pack_stream(mavlink.MAVLINK_MSG_ID_HEARTBEAT))
        elif ev.kind == "reached":
            self.broadcast(self.pack(mavlink.MAVLink_mission_item_reached_message(ev.value)))
        elif ev.kind == "current":
            self.broadcast(self.pack_stream(mavlink.MAVLINK_MSG_ID_MISSION_CURRENT))
        elif ev.kind == "home":
            self.broadcast(self.pack_stream(mavlink.MAVLINK_MSG_ID_HOME_POSITION))
        elif ev.kind == "text":
            self.text(str(ev.value), ev.severity)

    # ---- input -----------------------------------------------------------------------------------
    def on_readable(self) -> None:
        """Drain the socket (bounded) and process or delay each datagram."""
        for _ in range(64):
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                self.counters.tx_errors += 1
                return
            self.counters.rx_datagrams += 1
            if self.radio_off:  # fault injection: a dead radio hears nothing
                continue
            if len(data) > MAX_DATAGRAM:
                self.counters.rx_oversized += 1
                continue
            addr = (addr[0], addr[1])
            if addr == self.gcs_addr and self.netem_up.active:
                delay = self.netem_up.decide()
                if delay is not None:
                    self.runner.delay.push(self.fleet.t_s + delay, self.handle_datagram, data, addr)
                continue
            self.handle_datagram(data, addr)

    def _parser(self, addr: Address) -> Any:
        parser = self.parsers.get(addr)
        if parser is None:
            parser = new_codec(self.sysid, AUTOPILOT_COMPONENT)
            if self.key is not None:
                allow = (lambda mav, msgid: True) if self.runner.allow_unsigned else None
                enable_signing(parser, self.key, sign_outgoing=False, allow_unsigned=allow)
            self.parsers[addr] = parser
            if len(self.parsers) > MAX_PEERS:
                self.parsers.popitem(last=False)
        else:
            self.parsers.move_to_end(addr)
        return parser

    def handle_datagram(self, data: bytes, addr: Address) -> None:
        """Decode and dispatch one datagram; nothing in it can raise out of here."""
        parser = self._parser(addr)
        try:
            msgs = parser.parse_buffer(data) or []
        except Exception:
            self.counters.rx_bad += 1
            self.parsers.pop(addr, None)
            return
        c = self.counters
        for msg in msgs:
            name = msg.get_type()
            if name == "BAD_DATA":
                if "signature" in str(getattr(msg, "reason", "")).lower():
                    c.rx_rejected += 1
                else:
                    c.rx_bad += 1
                continue
            c.rx_messages += 1
            handler = self.handlers.get(name)
            if handler is None:
                if name not in IGNORED:
                    c.rx_unhandled += 1
                continue
            target = getattr(msg, "target_system", None)
            if target is not None and target not in (0, self.sysid):
                c.rx_not_for_me += 1
                continue
            comp = getattr(msg, "target_component", None)
            if comp is not None and comp not in (0, AUTOPILOT_COMPONENT):
                c.rx_not_for_me += 1
                continue
            if addr not in (self.gcs_addr, self.api_addr):
                self.peers_seen[addr] = time.monotonic()
                if len(self.peers_seen) > 8:
                    self.peers_seen.pop(next(iter(self.peers_seen)))
            try:
                handler(msg, addr)
            except Exception:
                c.rx_handler_errors += 1

    # ---- handlers --------------------------------------------------------------------------------
    def _on_heartbeat(self, msg: Any, addr: Address) -> None:
        if msg.type == mavlink.MAV_TYPE_GCS:
            self.fleet.gcs_heartbeat(self.i)

    def _on_timesync(self, msg: Any, addr: Address) -> None:
        if msg.tc1 == 0:
            now_ns = int(self.fleet.t_s * 1e9)
            self.send(self.pack(mavlink.MAVLink_timesync_message(now_ns, msg.ts1)), addr)

    def _on_set_mode(self, msg: Any, addr: Address) -> None:
        if msg.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            result, reason = self.fleet.set_mode(self.i, int(msg.custom_mode))
            if result != ACCEPTED:
                self.text(f"mode change denied: {reason}", mavlink.MAV_SEVERITY_WARNING, addr)

    def _reject_setpoint(self, reason: str, addr: Address) -> None:
        self.counters.setpoints_rejected += 1
        self.text(f"setpoint ignored: {reason}", mavlink.MAV_SEVERITY_WARNING, addr)

    def _apply_setpoint(
        self,
        mask: int,
        pos: np.ndarray,
        vel: np.ndarray,
        acc: np.ndarray,
        addr: Address,
    ) -> None:
        pos_used = (mask & 0x3) != 0x3
        vel_used = (mask & 0x18) != 0x18
        acc_used = (mask & 0xC0) != 0xC0
        used = [pos] if pos_used else []
        used += [vel] if vel_used else []
        used += [acc] if acc_used else []
        if not used:
            self._reject_setpoint("type_mask uses no position, velocity or acceleration", addr)
            return
        if not all(np.all(np.isfinite(v)) for v in used):
            self._reject_setpoint("NaN or infinite value", addr)
            return
        if (
            (pos_used and np.abs(pos).max() > LIMIT_POS_M)
            or (vel_used and np.abs(vel).max() > LIMIT_VEL_M_S)
            or (acc_used and np.abs(acc).max() > LIMIT_ACC_M_S2)
        ):
            self._reject_setpoint("value out of range", addr)
            return
        kind = SP_POS if pos_used else SP_VEL if vel_used else SP_ACC
        self.fleet.setpoint(self.i, kind, pos, vel if vel_used else np.zeros(3), acc)

    def _on_setpoint_local(self, msg: Any, addr: Address) -> None:
        frame = msg.coordinate_frame
        if frame not in LOCAL_FRAMES:
            self._reject_setpoint(f"frame {frame} unsupported", addr)
            return
        offset, rotate = LOCAL_FRAMES[frame]
        mask = int(msg.type_mask)
        here = self.fleet.position_ned_m()[self.i]
        pos = np.array([msg.x, msg.y, msg.z], dtype=float)
        vel = np.array([msg.vx, msg.vy, msg.vz], dtype=float)
        acc = np.array([msg.afx, msg.afy, msg.afz], dtype=float)
        if mask & 0x4:
            pos[2] = 0.0 if offset else here[2]
        if mask & 0x20:
            vel[2] = 0.0
        if rotate:
            yaw = float(self.fleet.attitude()[2][self.i])
            c, s = math.cos(yaw), math.sin(yaw)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            pos, vel, acc = rot @ pos, rot @ vel, rot @ acc
        if offset:
            pos = here + pos
        self._apply_setpoint(mask, pos, vel, acc, addr)

    def _on_setpoint_global(self, msg: Any, addr: Address) -> None:
        frame = msg.coordinate_frame
        if frame not in GLOBAL_SP_FRAMES:
            self._reject_setpoint(f"frame {frame} unsupported", addr)
            return
        mask = int(msg.type_mask)
        origin = self.runner.origin
        pos = np.full(3, np.nan)
        if (mask & 0x3) != 0x3:
            if abs(msg.lat_int) > 900_000_000 or abs(msg.lon_int) > 1_800_000_000:
                self._reject_setpoint("latitude/longitude out of range", addr)
                return
            alt_amsl = msg.alt + origin.alt_m if GLOBAL_SP_FRAMES[frame] else msg.alt
            if mask & 0x4:
                alt_amsl = origin.alt_m - float(self.fleet.position_ned_m()[self.i, 2])
            pos = np.array(origin.geodetic_to_ned(msg.lat_int * 1e-7, msg.lon_int * 1e-7, alt_amsl))
        vel = np.array([msg.vx, msg.vy, 0.0 if mask & 0x20 else msg.vz], dtype=float)
        acc = np.array([msg.afx, msg.afy, msg.afz], dtype=float)
        self._apply_setpoint(mask, pos, vel, acc, addr)

    def _on_accel_sequence(self, msg: Any, addr: Address) -> None:
        if self.fleet.kind != "ugv":
            self.counters.rx_unhandled += 1
            return
        count = int(msg.count)
        acc = np.column_stack([msg.acc_n[:count], msg.acc_e[:count]]) if count else None
        if not 1 <= count <= 8 or msg.dt_ms <= 0:
            self._reject_setpoint(f"sequence count {count} / dt_ms {msg.dt_ms} invalid", addr)
            return
        if not np.all(np.isfinite(acc)) or np.abs(acc).max() > LIMIT_ACC_M_S2:
            self._reject_setpoint("sequence acceleration NaN or out of range", addr)
            return
        self.fleet.insert_sequence(  # type: ignore[attr-defined]
            self.i, int(msg.plan_id), msg.time_usec * 1e-6, msg.dt_ms * 1e-3, acc
        )

    def _on_follow_target(self, msg: Any, addr: Address) -> None:
        if self.fleet.kind != "uav":
            self.counters.rx_unhandled += 1
            return
        vel = np.array(msg.vel[:3], dtype=float) if msg.est_capabilities & 2 else np.zeros(3)
        if (
            abs(msg.lat) > 900_000_000
            or abs(msg.lon) > 1_800_000_000
            or not _finite(msg.alt)
            or not np.all(np.isfinite(vel))
            or np.abs(vel).max() > LIMIT_VEL_M_S
        ):
            self._reject_setpoint("FOLLOW_TARGET out of range", addr)
            return
        pos = np.array(self.runner.origin.geodetic_to_ned(msg.lat * 1e-7, msg.lon * 1e-7, msg.alt))
        self.fleet.offer_centre(self.i, msg.timestamp * 1e-3, pos, vel)  # type: ignore[attr-defined]

    # ---- commands --------------------------------------------------------------------------------
    def _ack(self, command: int, result: int, msg: Any, addr: Address) -> None:
        ack = mavlink.MAVLink_command_ack_message(
            command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        self.send(self.pack(ack), addr)

    def _on_command_long(self, msg: Any, addr: Address) -> None:
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        self._command(msg, addr, p, None)

    def _on_command_int(self, msg: Any, addr: Address) -> None:
        p = (msg.param1, msg.param2, msg.param3, msg.param4, float(msg.x), float(msg.y), msg.z)
        self._command(msg, addr, p, int(msg.frame))

    def _command(self, msg: Any, addr: Address, p: tuple, frame: int | None) -> None:
        self.counters.commands += 1
        handler = self.commands.get(msg.command)
        if handler is None:
            result, reason, after = UNSUPPORTED, "", None
        else:
            result, reason, after = handler(p, frame, msg, addr)
        if result != ACCEPTED:
            self.counters.commands_denied += 1
        self._ack(msg.command, result, msg, addr)
        if reason:
            self.text(reason, mavlink.MAV_SEVERITY_WARNING, addr)
        if after is not None:
            after()

    def _alt_rel(self, value: float, frame: int | None) -> float:
        """A command's altitude as metres above home (COMMAND_LONG altitudes are AMSL)."""
        if frame is not None and frame in (3, 6, 10, 11):
            return value
        return value - self.runner.origin.alt_m

    def _latlon_to_ne(self, lat: float, lon: float, is_int: bool) -> tuple[float, float]:
        scale = 1e-7 if is_int else 1.0
        n, e, _ = self.runner.origin.geodetic_to_ned(lat * scale, lon * scale, 0.0)
        return n, e

    def _cmd_arm(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[0]) or p[0] not in (0.0, 1.0):
            return DENIED, f"arm param1 {p[0]} must be 0 or 1", None
        result, reason = self.fleet.arm(self.i, p[0] == 1.0, force=p[1] == FORCE_MAGIC)
        return result, (f"arming denied: {reason}" if reason else ""), None

    def _cmd_takeoff(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if self.fleet.kind != "uav":
            return UNSUPPORTED, "rovers cannot take off", None
        if math.isinf(p[6]):
            return DENIED, "takeoff altitude not finite", None
        alt = None if (math.isnan(p[6]) or p[6] == 0.0) else self._alt_rel(p[6], frame)
        result, reason = self.fleet.takeoff(self.i, alt)  # type: ignore[attr-defined]
        return result, (f"takeoff denied: {reason}" if reason else ""), None

    def _cmd_land(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if self.fleet.kind != "uav":
            return UNSUPPORTED, "rovers cannot land", None
        lat, lon = p[4], p[5]
        point = None
        if _finite(lat, lon) and (lat != 0.0 or lon != 0.0):
            if abs(lat) > (9e8 if frame is not None else 90.0):
                return DENIED, "land latitude out of range", None
            point = self._latlon_to_ne(lat, lon, frame is not None)
        result, reason = self.fleet.land(self.i, point)  # type: ignore[attr-defined]
        return result, reason, None

    def _cmd_rtl(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        result, reason = self.fleet.set_mode(self.i, RTL)
        return result, reason, None

    def _cmd_set_mode(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        base, main = p[0], p[1]
        sub = p[2] if _finite(p[2]) else 0.0
        if not _finite(base, main) or not int(base) & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return DENIED, "DO_SET_MODE needs a custom mode", None
        main_i, sub_i = int(main), int(sub)
        if main_i != main or not 1 <= main_i <= 8:
            return DENIED, f"custom main mode {main} out of range", None
        if main_i == px4.Px4Main.AUTO and not 1 <= sub_i <= 9:
            return DENIED, f"auto sub mode {sub} out of range", None
        custom = px4.encode(main_i, sub_i if main_i == px4.Px4Main.AUTO else 0)
        result, reason = self.fleet.set_mode(self.i, custom)
        return result, reason, None

    def _cmd_message_interval(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[0], p[1]) or p[0] != int(p[0]) or p[1] < -1:
            return DENIED, "SET_MESSAGE_INTERVAL params out of range", None
        stream = self.rt.streams.get(int(p[0]))
        if stream is None:
            return UNSUPPORTED, "", None
        stream.set_interval(self.i, p[1], self.fleet.t_s)
        return ACCEPTED, "", None

    def _cmd_get_interval(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[0]):
            return DENIED, "", None
        stream = self.rt.streams.get(int(p[0]))
        if stream is None:
            return UNSUPPORTED, "", None
        iv = stream.interval_s[self.i]
        us = -1 if not math.isfinite(iv) else round(iv * 1e6)
        reply = mavlink.MAVLink_message_interval_message(int(p[0]), us)
        return ACCEPTED, "", lambda: self.send(self.pack(reply), addr)

    def _cmd_request_message(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[0]) or p[0] != int(p[0]) or p[0] < 0:
            return DENIED, "REQUEST_MESSAGE id out of range", None
        msgid = int(p[0])
        if msgid not in self.rt.streams:
            return UNSUPPORTED, "", None
        return ACCEPTED, "", lambda: self.send(self.pack_stream(msgid), addr)

    def _cmd_capabilities(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        mid = mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION
        return ACCEPTED, "", lambda: self.send(self.pack_stream(mid), addr)

    def _cmd_get_home(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        mid = mavlink.MAVLINK_MSG_ID_HOME_POSITION
        return ACCEPTED, "", lambda: self.send(self.pack_stream(mid), addr)

    def _cmd_set_home(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if _finite(p[0]) and p[0] == 1.0:
            self.fleet.set_home(self.i, None)
            return ACCEPTED, "", None
        if not _finite(p[4], p[5]) or abs(p[4]) > (9e8 if frame is not None else 90.0):
            return DENIED, "home latitude/longitude invalid", None
        n, e = self._latlon_to_ne(p[4], p[5], frame is not None)
        self.fleet.set_home(self.i, np.array([n, e, 0.0]))
        return ACCEPTED, "", None

    def _cmd_change_speed(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[1]):
            return DENIED, "speed not finite", None
        if p[1] < 0:  # -1: no change (MAVLink)
            return ACCEPTED, "", None
        result, reason = self.fleet.change_speed(self.i, p[1])
        return result, reason, None

    def _cmd_reposition(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[4], p[5]) or abs(p[4]) > (9e8 if frame is not None else 90.0):
            return DENIED, "reposition latitude/longitude invalid", None
        ne = self._latlon_to_ne(p[4], p[5], frame is not None)
        alt = self._alt_rel(p[6], frame) if _finite(p[6]) else math.nan
        result, reason = self.fleet.reposition(self.i, ne, alt)  # type: ignore[attr-defined]
        return result, reason, None

    def _cmd_mission_start(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if _finite(p[0]) and p[0] >= 0 and not self.fleet.set_mission_current(self.i, int(p[0])):
            return DENIED, "mission item out of range", None
        result, reason = self.fleet.set_mode(self.i, MISSION)
        return result, reason, None

    def _cmd_mission_current(self, p: tuple, frame: int | None, msg: Any, addr: Address) -> tuple:
        if not _finite(p[0]) or not self.fleet.set_mission_current(self.i, int(p[0])):
            return DENIED, "mission item out of range", None
        return ACCEPTED, "", None

    # ---- parameters ------------------------------------------------------------------------------
    def _param_frames(self, ks: list[int]) -> list[bytes]:
        table = self.params
        n = len(ks)
        seq0 = self._next_seq(n)
        cols = {
            "param_id": [table.name(k).encode() for k in ks],
            "param_value": [table.value(k) for k in ks],
            "param_type": mavlink.MAV_PARAM_TYPE_REAL32,
            "param_count": len(table),
            "param_index": ks,
        }
        packer = self.runner.param_packer
        seqs = (np.arange(n) + seq0) & 0xFF
        frames = packer.pack(cols, seqs, np.full(n, self.sysid), 1, self.key is not None)
        return [self.sign(f) for f in frames] if self.key is not None else frames

    def _on_param_list(self, msg: Any, addr: Address) -> None:
        frames = self._param_frames(list(range(len(self.params))))
        for k in range(0, len(frames), 10):
            self.send(b"".join(frames[k : k + 10]), addr)

    def _on_param_read(self, msg: Any, addr: Address) -> None:
        if msg.param_index >= 0:
            k = msg.param_index if msg.param_index < len(self.params) else None
        else:
            k = self.params.find(msg.param_id)
        if k is not None:
            self.send(self._param_frames([k])[0], addr)

    def _on_param_set(self, msg: Any, addr: Address) -> None:
        k, reason = self.params.set(msg.param_id, float(msg.param_value))
        if reason:
            self.text(reason, mavlink.MAV_SEVERITY_WARNING, addr)
        if k is not None:
            frame = self._param_frames([k])[0]
            self.send(frame, addr)
            if addr != self.gcs_addr and not reason:
                self.send(frame, self.gcs_addr)

    # ---- missions --------------------------------------------------------------------------------
    def _mission_ack(self, result: int, msg: Any, addr: Address, mission_type: int = 0) -> None:
        ack = mavlink.MAVLink_mission_ack_message(
            msg.get_srcSystem(), msg.get_srcComponent(), result, mission_type
        )
        self.send(self.pack(ack), addr)

    def _request_item(self) -> None:
        up = self.upload
        assert up is not None
        req = mavlink.MAVLink_mission_request_int_message(
            up["sys"], up["comp"], up["next"], up["type"]
        )
        self.send(self.pack(req), up["addr"])
        up["deadline"] = time.monotonic() + MISSION_TIMEOUT_S

    def _on_mission_count(self, msg: Any, addr: Address) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        if mtype != 0:
            self._mission_ack(mavlink.MAV_MISSION_UNSUPPORTED, msg, addr, mtype)
            return
        if msg.count == 0:
            self.upload = None
            self.fleet.set_mission(self.i, [])
            self._mission_ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr)
            return
        if msg.count > 1000:
            self._mission_ack(mavlink.MAV_MISSION_NO_SPACE, msg, addr)
            return
        self.upload = {
            "addr": addr,
            "sys": msg.get_srcSystem(),
            "comp": msg.get_srcComponent(),
            "count": int(msg.count),
            "items": [],
            "next": 0,
            "retries": 0,
            "type": mtype,
        }
        self.runner.pending_uploads.add(self)
        self._request_item()

    def _on_mission_item(self, msg: Any, addr: Address) -> None:
        up = self.upload
        if up is None or addr != up["addr"] or int(getattr(msg, "mission_type", 0)) != up["type"]:
            return
        if msg.seq != up["next"]:
            self._request_item()  # out of order: ask again for the one we need
            return
        is_int = msg.get_type() == "MISSION_ITEM_INT"
        global_frame = msg.frame not in (mavlink.MAV_FRAME_MISSION,) and msg.frame < 20
        x = int(msg.x) if is_int else round(msg.x * 1e7) if global_frame else 0
        y = int(msg.y) if is_int else round(msg.y * 1e7) if global_frame else 0
        item = MissionItem(
            int(msg.seq),
            int(msg.frame),
            int(msg.command),
            int(msg.current),
            int(msg.autocontinue),
            float(msg.param1),
            float(msg.param2),
            float(msg.param3),
            float(msg.param4),
            x,
            y,
            float(msg.z),
            up["type"],
        )
        result = check_item(item)
        if result != mavlink.MAV_MISSION_ACCEPTED:
            self.upload = None
            self.runner.pending_uploads.discard(self)
            self._mission_ack(result, msg, addr)
            self.text(f"mission item {item.seq} rejected ({result})", 4, addr)
            return
        up["items"].append(item)
        up["next"] += 1
        up["retries"] = 0
        if up["next"] >= up["count"]:
            self.upload = None
            self.runner.pending_uploads.discard(self)
            self.fleet.set_mission(self.i, up["items"])
            self._mission_ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr)
        else:
            self._request_item()

    def poll_upload(self, now_wall: float) -> None:
        """Mission-upload timeout: re-request the missing item, give up after 5 retries."""
        up = self.upload
        if up is None:
            self.runner.pending_uploads.discard(self)
            return
        if now_wall < up["deadline"]:
            return
        up["retries"] += 1
        if up["retries"] > MISSION_RETRIES:
            self.upload = None
            self.runner.pending_uploads.discard(self)
            ack = mavlink.MAVLink_mission_ack_message(
                up["sys"], up["comp"], mavlink.MAV_MISSION_OPERATION_CANCELLED, up["type"]
            )
            self.send(self.pack(ack), up["addr"])
            return
        self._request_item()

    def _on_mission_request_list(self, msg: Any, addr: Address) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        count = len(self.fleet.missions[self.i]) if mtype == 0 else 0
        reply = mavlink.MAVLink_mission_count_message(
            msg.get_srcSystem(), msg.get_srcComponent(), count, mtype
        )
        self.send(self.pack(reply), addr)

    def _on_mission_request(self, msg: Any, addr: Address) -> None:
        items = self.fleet.missions[self.i]
        mtype = int(getattr(msg, "mission_type", 0))
        if mtype != 0 or not 0 <= msg.seq < len(items):
            self._mission_ack(mavlink.MAV_MISSION_INVALID_SEQUENCE, msg, addr, mtype)
            return
        it = items[msg.seq]
        current = 1 if msg.seq == self.fleet.mission_seq[self.i] else 0
        sys, comp = msg.get_srcSystem(), msg.get_srcComponent()
        if msg.get_type() == "MISSION_REQUEST_INT":
            reply = mavlink.MAVLink_mission_item_int_message(
                sys, comp, it.seq, it.frame, it.command, current, it.autocontinue,
                it.param1, it.param2, it.param3, it.param4, it.x, it.y, it.z, 0,
            )  # fmt: skip
        else:
            reply = mavlink.MAVLink_mission_item_message(
                sys, comp, it.seq, it.frame, it.command, current, it.autocontinue,
                it.param1, it.param2, it.param3, it.param4, it.x * 1e-7, it.y * 1e-7, it.z, 0,
            )  # fmt: skip
        self.send(self.pack(reply), addr)

    def _on_mission_clear(self, msg: Any, addr: Address) -> None:
        mtype = int(getattr(msg, "mission_type", 0))
        if mtype in (0, mavlink.MAV_MISSION_TYPE_ALL):
            self.fleet.set_mission(self.i, [])
        self._mission_ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr, mtype)

    def _on_mission_set_current(self, msg: Any, addr: Address) -> None:
        if self.fleet.set_mission_current(self.i, int(msg.seq)):
            return
        self._mission_ack(mavlink.MAV_MISSION_INVALID_SEQUENCE, msg, addr)

    # ---- MAVFTP: NAK everything so clients (MAVProxy) fall back to the plain protocols -----------
    def _on_ftp(self, msg: Any, addr: Address) -> None:
        req = bytes(msg.payload)
        if len(req) < 12:
            return
        payload = bytearray(251)
        payload[0:2] = req[0:2]  # sequence number echoed
        payload[2] = req[2]  # session
        payload[3] = 129  # NAK
        payload[4] = 1  # data size
        payload[5] = req[3]  # the request's opcode
        payload[12] = 1  # kErrFail
        reply = mavlink.MAVLink_file_transfer_protocol_message(
            0, msg.get_srcSystem(), msg.get_srcComponent(), list(payload)
        )
        self.send(self.pack(reply), addr)

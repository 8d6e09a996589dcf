"""One simulated MAVLink autopilot per vehicle, on its own UDP socket.

Each vehicle has its own port and sysid, as a real fleet's radios would, so a control center
is tested against per-vehicle links, not one multiplexed stream. Inbound: one robust-parsing
codec per remote address (signing-aware); every decoded message goes through one explicit
name -> handler table (deliberately ignored types are listed); malformed, unsigned or wrongly
signed input is counted and dropped; a handler that raises is counted, never fatal. Replies go
to the address the request came from; periodic telemetry goes to the GCS address, the API port
and any other peer heard recently. Traffic from or to the GCS address passes the netem layer;
everything else is clean. The protocols themselves live in commands, setpoints,
mission_protocol and param_protocol; this class owns the socket and the dispatch.
"""

from __future__ import annotations

import math
import socket
import time
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.assignment import VehicleSlot
from vehicles_sim.fleet.base import Event, FleetBase
from vehicles_sim.link.commands import CommandHandlers
from vehicles_sim.link.context import (
    AUTOPILOT_COMPONENT,
    Address,
    EndpointCounters,
    LinkServices,
    VehicleLink,
)
from vehicles_sim.link.mission_protocol import MissionProtocol
from vehicles_sim.link.param_protocol import ParamProtocol
from vehicles_sim.link.setpoints import SetpointHandlers
from vehicles_sim.link.telemetry import KindTelemetry
from vehicles_sim.netem import Netem
from vehicles_sim.params import ParamSpec, ParamTable

MessageHandler = Callable[[Any, Address], None]
MAX_PEERS = 32
MAX_DATAGRAM = 16384
PEER_STREAM_S = 5.0
MAX_STREAM_PEERS = 8
RX_BURST = 64  # datagrams per readable event, so one chatty peer cannot starve the loop
TEXT_INTERVAL_S = 1.0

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


class VehicleEndpoint:
    """The MAVLink face of fleet row `slot.kind_index`."""

    def __init__(
        self,
        services: LinkServices,
        fleet: FleetBase,
        telemetry: KindTelemetry,
        param_specs: tuple[ParamSpec, ...],
        slot: VehicleSlot,
        sock: socket.socket,
        gcs_addr: Address,
        api_addr: Address | None,
        netem_up: Netem,
        netem_down: Netem,
    ) -> None:
        self.services = services
        self.fleet = fleet
        self.telemetry = telemetry
        self.slot = slot
        self.i = slot.kind_index
        self.sysid = slot.sysid
        self.sock = sock
        self.gcs_addr = gcs_addr
        self.api_addr = api_addr
        self.netem_up = netem_up
        self.netem_down = netem_down
        self.counters = EndpointCounters()
        self.key = services.signing_key
        self.radio_off = False  # fault injection (vehicles_sim.faults)
        self.link = VehicleLink(telemetry.link, self.i)
        self.parsers: OrderedDict[Address, Any] = OrderedDict()
        self.peers_seen: dict[Address, float] = {}
        self.last_text: dict[str, float] = {}
        self.params = ParamTable(param_specs, fleet, self.i, self.sysid)
        self.commands = CommandHandlers(
            fleet, self.i, services.origin, telemetry, self, self.counters
        )
        self.setpoints = SetpointHandlers(fleet, self.i, services.origin, self, self.counters)
        self.missions = MissionProtocol(fleet, self.i, self, services.polls)
        self.param_protocol = ParamProtocol(self.params, self.link, services.param_packer, self)
        self.handlers = self._dispatch_table()

    def _dispatch_table(self) -> dict[str, MessageHandler]:
        """Message name -> handler, for every type the vehicle acts on."""
        cmd, sp, mp, pp = self.commands, self.setpoints, self.missions, self.param_protocol
        return {
            "HEARTBEAT": self._on_heartbeat,
            "COMMAND_LONG": cmd.on_command_long,
            "COMMAND_INT": cmd.on_command_int,
            "SET_MODE": cmd.on_set_mode,
            "SET_POSITION_TARGET_LOCAL_NED": sp.on_local,
            "SET_POSITION_TARGET_GLOBAL_INT": sp.on_global,
            "SWARM_ACCEL_SEQUENCE": sp.on_accel_sequence,
            "FOLLOW_TARGET": sp.on_follow_target,
            "PARAM_REQUEST_LIST": pp.on_request_list,
            "PARAM_REQUEST_READ": pp.on_request_read,
            "PARAM_SET": pp.on_set,
            "MISSION_COUNT": mp.on_count,
            "MISSION_ITEM_INT": mp.on_item,
            "MISSION_ITEM": mp.on_item,
            "MISSION_REQUEST_LIST": mp.on_request_list,
            "MISSION_REQUEST_INT": mp.on_request,
            "MISSION_REQUEST": mp.on_request,
            "MISSION_CLEAR_ALL": mp.on_clear,
            "MISSION_SET_CURRENT": mp.on_set_current,
            "FILE_TRANSFER_PROTOCOL": self._on_ftp,
            "TIMESYNC": self._on_timesync,
        }

    # ---- identity --------------------------------------------------------------------------------
    @property
    def local_port(self) -> int:
        """UDP port this vehicle listens on."""
        return int(self.sock.getsockname()[1])

    # ---- output ----------------------------------------------------------------------------------
    def pack(self, msg: Any) -> bytes:
        """pymavlink-pack one message with this vehicle's sequence (and signing state)."""
        return self.link.pack(msg)

    def pack_stream(self, msgid: int) -> bytes:
        """One message of a stream definition for this vehicle (REQUEST_MESSAGE, events)."""
        return self.telemetry.pack_one(self.i, msgid)

    def send(self, data: bytes, addr: Address) -> None:
        """Send to one address; the GCS address goes through the downlink netem."""
        if self.radio_off:
            return
        if addr == self.gcs_addr and self.netem_down.active:
            delay = self.netem_down.decide()
            if delay is None:
                return
            self.services.delay.push(self.fleet.t_s + delay, self._sendto, data, addr)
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
        for _ in range(RX_BURST):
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
                    self.services.delay.push(
                        self.fleet.t_s + delay, self.handle_datagram, data, addr
                    )
                continue
            self.handle_datagram(data, addr)

    def _parser(self, addr: Address) -> Any:
        parser = self.parsers.get(addr)
        if parser is None:
            parser = new_codec(self.sysid, AUTOPILOT_COMPONENT)
            if self.key is not None:
                allow = (lambda mav, msgid: True) if self.services.allow_unsigned else None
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
                if len(self.peers_seen) > MAX_STREAM_PEERS:
                    self.peers_seen.pop(next(iter(self.peers_seen)))
            try:
                handler(msg, addr)
            except Exception:
                c.rx_handler_errors += 1

    # ---- link housekeeping -----------------------------------------------------------------------
    def _on_heartbeat(self, msg: Any, addr: Address) -> None:
        if msg.type == mavlink.MAV_TYPE_GCS:
            self.fleet.gcs_heartbeat(self.i)

    def _on_timesync(self, msg: Any, addr: Address) -> None:
        if msg.tc1 == 0:
            now_ns = int(self.fleet.t_s * 1e9)
            self.send(self.pack(mavlink.MAVLink_timesync_message(now_ns, msg.ts1)), addr)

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

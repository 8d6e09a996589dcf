"""The MAVLink mission protocol for one vehicle: upload and download of plain missions.

Upload is driven by the vehicle: MISSION_COUNT, then MISSION_REQUEST_INT for each item in
order, re-requesting after MISSION_TIMEOUT_S and cancelling after MISSION_RETRIES silent
timeouts, then one MISSION_ACK. Items are checked one by one as they arrive; the fleet only
sees a complete, valid mission. Only mission type 0 (waypoints) exists here: fences and rally
points are answered UNSUPPORTED / empty. Deadlines are in wall time (a GCS retries on wall
time whatever the simulation's time scale), read from an injectable clock for tests.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.autopilot.mission import MissionItem, check_item
from vehicles_sim.fleet.base import FleetBase
from vehicles_sim.link.context import Address, Clock, Outbox, PollRegistry

MISSION_TIMEOUT_S = 1.5
MISSION_RETRIES = 5
MAX_ITEMS = 1000


@dataclass(slots=True)
class Upload:
    """An upload in progress: who sends it, how far it got."""

    addr: Address
    sys: int
    comp: int
    count: int
    mission_type: int
    items: list[MissionItem] = field(default_factory=list)
    next: int = 0
    retries: int = 0
    deadline: float = 0.0


def _mission_type(msg: Any) -> int:
    return int(getattr(msg, "mission_type", 0))  # absent on MAVLink 1 messages


def item_from_message(msg: Any, mission_type: int) -> MissionItem:
    """A MISSION_ITEM_INT, or a MISSION_ITEM (float degrees -> degE7 in global frames)."""
    is_int = msg.get_type() == "MISSION_ITEM_INT"
    global_frame = msg.frame not in (mavlink.MAV_FRAME_MISSION,) and msg.frame < 20
    x = int(msg.x) if is_int else round(msg.x * 1e7) if global_frame else 0
    y = int(msg.y) if is_int else round(msg.y * 1e7) if global_frame else 0
    return MissionItem(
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
        mission_type,
    )


class MissionProtocol:
    """MISSION_* for vehicle row `i` of `fleet`; registers with `polls` while uploading."""

    def __init__(
        self,
        fleet: FleetBase,
        i: int,
        out: Outbox,
        polls: PollRegistry,
        clock: Clock = time.monotonic,
    ) -> None:
        self.fleet = fleet
        self.i = i
        self.out = out
        self.polls = polls
        self.clock = clock
        self.upload: Upload | None = None

    # ---- replies ---------------------------------------------------------------------------------
    def _ack(self, result: int, msg: Any, addr: Address, mission_type: int = 0) -> None:
        ack = mavlink.MAVLink_mission_ack_message(
            msg.get_srcSystem(), msg.get_srcComponent(), result, mission_type
        )
        self.out.send(self.out.pack(ack), addr)

    def _request_item(self, up: Upload) -> None:
        req = mavlink.MAVLink_mission_request_int_message(up.sys, up.comp, up.next, up.mission_type)
        self.out.send(self.out.pack(req), up.addr)
        up.deadline = self.clock() + MISSION_TIMEOUT_S

    def _finish(self) -> None:
        self.upload = None
        self.polls.discard(self)

    # ---- upload ----------------------------------------------------------------------------------
    def on_count(self, msg: Any, addr: Address) -> None:
        """MISSION_COUNT: start an upload (0 items: clear), replacing any upload in progress."""
        mtype = _mission_type(msg)
        if mtype != 0:
            self._ack(mavlink.MAV_MISSION_UNSUPPORTED, msg, addr, mtype)
            return
        if msg.count == 0:
            self.upload = None
            self.fleet.set_mission(self.i, [])
            self._ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr)
            return
        if msg.count > MAX_ITEMS:
            self._ack(mavlink.MAV_MISSION_NO_SPACE, msg, addr)
            return
        up = Upload(addr, msg.get_srcSystem(), msg.get_srcComponent(), int(msg.count), mtype)
        self.upload = up
        self.polls.add(self)
        self._request_item(up)

    def on_item(self, msg: Any, addr: Address) -> None:
        """MISSION_ITEM(_INT): the next item of the upload from the uploader's address."""
        up = self.upload
        if up is None or addr != up.addr or _mission_type(msg) != up.mission_type:
            return
        if msg.seq != up.next:
            self._request_item(up)  # out of order: ask again for the one we need
            return
        item = item_from_message(msg, up.mission_type)
        result = check_item(item)
        if result != mavlink.MAV_MISSION_ACCEPTED:
            self._finish()
            self._ack(result, msg, addr)
            self.out.text(
                f"mission item {item.seq} rejected ({result})", mavlink.MAV_SEVERITY_WARNING, addr
            )
            return
        up.items.append(item)
        up.next += 1
        up.retries = 0
        if up.next >= up.count:
            self._finish()
            self.fleet.set_mission(self.i, up.items)
            self._ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr)
        else:
            self._request_item(up)

    def poll(self, now_wall: float) -> None:
        """Upload timeout: re-request the missing item, cancel after MISSION_RETRIES."""
        up = self.upload
        if up is None:
            self.polls.discard(self)
            return
        if now_wall < up.deadline:
            return
        up.retries += 1
        if up.retries > MISSION_RETRIES:
            self._finish()
            ack = mavlink.MAVLink_mission_ack_message(
                up.sys, up.comp, mavlink.MAV_MISSION_OPERATION_CANCELLED, up.mission_type
            )
            self.out.send(self.out.pack(ack), up.addr)
            return
        self._request_item(up)

    # ---- download and the rest -------------------------------------------------------------------
    def on_request_list(self, msg: Any, addr: Address) -> None:
        """MISSION_REQUEST_LIST: MISSION_COUNT (0 for other mission types)."""
        mtype = _mission_type(msg)
        count = len(self.fleet.missions[self.i]) if mtype == 0 else 0
        reply = mavlink.MAVLink_mission_count_message(
            msg.get_srcSystem(), msg.get_srcComponent(), count, mtype
        )
        self.out.send(self.out.pack(reply), addr)

    def on_request(self, msg: Any, addr: Address) -> None:
        """MISSION_REQUEST(_INT): one item, answered in the form it was asked for."""
        items = self.fleet.missions[self.i]
        mtype = _mission_type(msg)
        if mtype != 0 or not 0 <= msg.seq < len(items):
            self._ack(mavlink.MAV_MISSION_INVALID_SEQUENCE, msg, addr, mtype)
            return
        it = items[msg.seq]
        current = 1 if msg.seq == self.fleet.mission_seq[self.i] else 0
        sys, comp = msg.get_srcSystem(), msg.get_srcComponent()
        reply: Any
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
        self.out.send(self.out.pack(reply), addr)

    def on_clear(self, msg: Any, addr: Address) -> None:
        """MISSION_CLEAR_ALL: the waypoints (type 0 or ALL); always ACCEPTED."""
        mtype = _mission_type(msg)
        if mtype in (0, mavlink.MAV_MISSION_TYPE_ALL):
            self.fleet.set_mission(self.i, [])
        self._ack(mavlink.MAV_MISSION_ACCEPTED, msg, addr, mtype)

    def on_set_current(self, msg: Any, addr: Address) -> None:
        """MISSION_SET_CURRENT: silent on success (MISSION_CURRENT follows), ACK on error."""
        if self.fleet.set_mission_current(self.i, int(msg.seq)):
            return
        self._ack(mavlink.MAV_MISSION_INVALID_SEQUENCE, msg, addr)

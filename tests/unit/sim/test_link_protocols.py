"""The simulator's link pieces on their own: no sockets, no runner, real fleets and real frames.

A fake outbox frames every reply with a real codec and parses it back, so these tests see the
same MAVLink a GCS would; the mission protocol runs on a fake clock.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from gcs.config import scenario_from_dict
from gcs.domain.frames import GeoOrigin
from gcs.link.codec import new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.base import ACCEPTED, DENIED, OFFBOARD, UNSUPPORTED, Capability, FleetBase
from vehicles_sim.fleet.uav import UavFleet
from vehicles_sim.fleet.ugv import UgvFleet
from vehicles_sim.link.commands import CommandHandlers
from vehicles_sim.link.context import (
    EndpointCounters,
    KindLinkState,
    LinkServices,
    PollRegistry,
    VehicleLink,
)
from vehicles_sim.link.framing import sign_frame
from vehicles_sim.link.mission_protocol import MISSION_RETRIES, MISSION_TIMEOUT_S, MissionProtocol
from vehicles_sim.link.param_protocol import FRAMES_PER_DATAGRAM, ParamProtocol
from vehicles_sim.link.setpoints import SetpointHandlers
from vehicles_sim.link.telemetry import KindContext, KindTelemetry, build_streams, stream_defs
from vehicles_sim.params import UAV_PARAMS, UGV_PARAMS, ParamTable
from vehicles_sim.spawn import initial_states

ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)
GCS = ("127.0.0.1", 14550)
PEER = ("127.0.0.1", 14600)
SCENARIO = scenario_from_dict(
    {
        "name": "unit",
        "uav": {
            "count": 1,
            "sysid_base": 1,
            "spawn": {
                "kind": "explicit",
                "states": [{"pos_ned_m": [0, 0, -500], "speed_m_s": 120}],
            },
        },
        "ugv": {"count": 2, "sysid_base": 101, "spawn": {"kind": "grid"}},
    }
)
_GCS_TX = new_codec(255, 190)


def from_gcs(msg: Any) -> Any:
    """`msg` as a vehicle would decode it: framed by a GCS (255/190) and parsed back."""
    data = msg.pack(_GCS_TX)
    _GCS_TX.seq = (_GCS_TX.seq + 1) % 256
    (parsed,) = new_codec(1, 1).parse_buffer(data) or []
    return parsed


class FakeOutbox:
    """Records what the protocols send; `messages()` decodes it."""

    def __init__(self, link: VehicleLink) -> None:
        self.gcs_addr = GCS
        self.link = link
        self.sent: list[tuple[bytes, tuple[str, int]]] = []
        self.texts: list[tuple[str, int, Any]] = []

    def pack(self, msg: Any) -> bytes:
        return self.link.pack(msg)

    def send(self, data: bytes, addr: tuple[str, int]) -> None:
        self.sent.append((data, addr))

    def text(self, message: str, severity: int = 6, addr: Any = None) -> None:
        self.texts.append((message, severity, addr))

    def messages(self, mtype: str | None = None) -> list[tuple[Any, tuple[str, int]]]:
        parser = new_codec(255, 190)
        out = []
        for data, addr in self.sent:
            for m in parser.parse_buffer(data) or []:
                if mtype is None or m.get_type() == mtype:
                    out.append((m, addr))
        return out


def ugv_fleet(n: int = 2) -> UgvFleet:
    st = initial_states(SCENARIO.ugv.spawn, n)
    return UgvFleet(st.pos_ned_m[:, :2], st.velocity_ne_m_s(), 3.0, 10.0, ORIGIN, 3)


def uav_fleet() -> UavFleet:
    st = initial_states(SCENARIO.uav.spawn, 1)
    return UavFleet([SCENARIO.uav.airframe], st.uav_state(), ORIGIN, 200.0, 300.0, 5.0)


def telemetry_for(fleet: FleetBase, key: bytes | None = None) -> KindTelemetry:
    n = fleet.n
    sysid = np.arange(1, n + 1, dtype=np.int64)
    ctx = KindContext(fleet, ORIGIN, 1, sysid, np.zeros(n, np.uint64), np.zeros(n, np.int64))
    defs = stream_defs(fleet.capabilities, 10.0, 1.0)
    streams = build_streams(defs, n, 0.02, 10.0, np.random.default_rng(0))
    return KindTelemetry(ctx, streams, KindLinkState(sysid, np.zeros(n, np.int64), key, 1000))


def wired(fleet: FleetBase) -> tuple[KindTelemetry, FakeOutbox, EndpointCounters]:
    tel = telemetry_for(fleet)
    return tel, FakeOutbox(VehicleLink(tel.link, 0)), EndpointCounters()


# ---- fleets: one typed interface -----------------------------------------------------------------
def test_capabilities_answer_unsupported_with_a_reason() -> None:
    ugv, uav = ugv_fleet(), uav_fleet()
    assert ugv.takeoff(0, 50.0) == (UNSUPPORTED, "rovers cannot take off")
    assert ugv.land(0, None) == (UNSUPPORTED, "rovers cannot land")
    assert not ugv.offer_centre(0, 0.0, np.zeros(3), np.zeros(3))
    assert not uav.insert_sequence(0, 1, 0.0, 0.1, np.zeros((2, 2)))
    assert uav.unsupported(Capability.TAKEOFF) == ""
    assert (
        uav.unsupported(Capability.ACCEL_SEQUENCE)
        == "fixed-wing UAVs cannot run acceleration sequences"
    )
    assert "state" in uav.truth_extras() and ugv.truth_extras() == {}


def test_sequence_status_streams_only_where_sequences_run() -> None:
    sid = mavlink.MAVLINK_MSG_ID_SWARM_SEQUENCE_STATUS
    assert sid in telemetry_for(ugv_fleet()).streams
    assert sid not in telemetry_for(uav_fleet()).streams


# ---- link state: one owner of sequence numbers and signing timestamps ----------------------------
def test_single_sends_and_the_vectorized_pass_share_one_sequence() -> None:
    fleet = ugv_fleet()
    tel = telemetry_for(fleet)
    link = VehicleLink(tel.link, 1)
    parser = new_codec(255, 190)

    def seq_of(data: bytes) -> list[int]:
        return [m.get_seq() for m in parser.parse_buffer(data) or []]

    seqs: list[int] = []
    for t in np.arange(0.02, 0.5, 0.02):
        buckets, _ = tel.due_frames(float(t))
        for data in buckets.get(1, []):
            seqs += seq_of(data)
        seqs += seq_of(link.pack(mavlink.MAVLink_ping_message(0, 0, 0, 0)))
        seqs += seq_of(tel.pack_one(1, mavlink.MAVLINK_MSG_ID_HEARTBEAT))
    assert seqs == [k & 0xFF for k in range(len(seqs))]
    assert int(tel.link.seq[0]) > 0 and int(tel.link.seq[0]) != int(tel.link.seq[1])


def test_signing_timestamps_advance_once_per_frame_whatever_path() -> None:
    key = bytes(range(32))
    state = KindLinkState(np.array([7, 8, 9]), np.array([0, 1, 2]), key, 5000)
    rows = [2, 0]
    frames = [b"\xfd\x01\x01abc", b"\xfd\x01\x01def"]
    assert state.sign_rows(rows, frames) == [
        sign_frame(frames[0], key, 2, 5000),
        sign_frame(frames[1], key, 0, 5000),
    ]
    assert state.sign(2, b"x") == sign_frame(b"x", key, 2, 5001)
    link = VehicleLink(state, 2)
    link.pack(mavlink.MAVLink_ping_message(0, 0, 0, 0))
    assert state.sign_ts.tolist() == [5001, 5000, 5003]


def test_poll_registry_polls_until_discarded() -> None:
    reg = PollRegistry()
    calls = []

    class Once:
        def poll(self, now_wall: float) -> None:
            calls.append(now_wall)
            reg.discard(self)

    item = Once()
    reg.add(item)
    assert reg and item in reg
    reg.poll(1.0)
    reg.poll(2.0)
    assert calls == [1.0] and not reg


# ---- mission protocol ----------------------------------------------------------------------------
class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def mission_setup() -> tuple[MissionProtocol, UgvFleet, FakeOutbox, PollRegistry, Clock]:
    fleet = ugv_fleet()
    _, out, _ = wired(fleet)
    polls, clock = PollRegistry(), Clock()
    return MissionProtocol(fleet, 0, out, polls, clock), fleet, out, polls, clock


def item(seq: int, command: int = mavlink.MAV_CMD_NAV_WAYPOINT) -> Any:
    return from_gcs(
        mavlink.MAVLink_mission_item_int_message(
            1, 1, seq, 6, command, 0, 1, 0, 0, 0, math.nan, 473980000 + seq, 85460000, 10.0, 0
        )
    )


def test_mission_upload_in_order_with_an_out_of_order_item() -> None:
    mp, fleet, out, polls, _ = mission_setup()
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 2, 0)), GCS)
    assert mp in polls
    mp.on_item(item(1), GCS)  # out of order: item 0 is asked for again
    mp.on_item(item(0), PEER)  # another address: ignored
    mp.on_item(item(0), GCS)
    mp.on_item(item(1), GCS)
    requests = [m.seq for m, addr in out.messages("MISSION_REQUEST_INT")]
    assert requests == [0, 0, 1]
    ((ack, addr),) = out.messages("MISSION_ACK")
    assert ack.type == mavlink.MAV_MISSION_ACCEPTED and addr == GCS
    assert (ack.target_system, ack.target_component) == (255, 190)
    assert [it.seq for it in fleet.missions[0]] == [0, 1]
    assert mp not in polls and mp.upload is None


def test_mission_upload_retries_on_the_clock_then_cancels() -> None:
    mp, fleet, out, polls, clock = mission_setup()
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 3, 0)), PEER)
    clock.now += MISSION_TIMEOUT_S - 0.01
    mp.poll(clock.now)  # not yet due
    assert len(out.messages("MISSION_REQUEST_INT")) == 1
    for _ in range(MISSION_RETRIES):
        clock.now += MISSION_TIMEOUT_S + 0.01
        polls.poll(clock.now)
    assert len(out.messages("MISSION_REQUEST_INT")) == 1 + MISSION_RETRIES
    assert out.messages("MISSION_ACK") == []
    clock.now += MISSION_TIMEOUT_S + 0.01
    polls.poll(clock.now)
    ((ack, addr),) = out.messages("MISSION_ACK")
    assert ack.type == mavlink.MAV_MISSION_OPERATION_CANCELLED and addr == PEER
    assert not polls and fleet.missions[0] == []


def test_mission_item_rejected_ends_the_upload() -> None:
    mp, fleet, out, polls, _ = mission_setup()
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 2, 0)), GCS)
    mp.on_item(item(0, command=60000), GCS)
    ((ack, _),) = out.messages("MISSION_ACK")
    assert ack.type == mavlink.MAV_MISSION_UNSUPPORTED
    assert out.texts == [(f"mission item 0 rejected ({ack.type})", 4, GCS)]
    assert not polls and fleet.missions[0] == []


def test_mission_count_edge_cases_and_download() -> None:
    mp, _, out, _, _ = mission_setup()
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 2, 1)), GCS)  # fence
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 5000, 0)), GCS)
    results = [m.type for m, _ in out.messages("MISSION_ACK")]
    assert results == [mavlink.MAV_MISSION_UNSUPPORTED, mavlink.MAV_MISSION_NO_SPACE]
    mp.on_count(from_gcs(mavlink.MAVLink_mission_count_message(1, 1, 1, 0)), GCS)
    mp.on_item(item(0), GCS)
    out.sent.clear()
    mp.on_request_list(from_gcs(mavlink.MAVLink_mission_request_list_message(1, 1, 0)), GCS)
    mp.on_request(from_gcs(mavlink.MAVLink_mission_request_int_message(1, 1, 0, 0)), GCS)
    mp.on_request(from_gcs(mavlink.MAVLink_mission_request_message(1, 1, 0, 0)), GCS)
    mp.on_request(from_gcs(mavlink.MAVLink_mission_request_int_message(1, 1, 3, 0)), GCS)
    kinds = [m.get_type() for m, _ in out.messages()]
    assert kinds == ["MISSION_COUNT", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK"]
    assert out.messages("MISSION_ITEM_INT")[0][0].x == 473980000
    assert out.messages("MISSION_ACK")[0][0].type == mavlink.MAV_MISSION_INVALID_SEQUENCE


# ---- commands ------------------------------------------------------------------------------------
def commands_for(fleet: FleetBase) -> tuple[CommandHandlers, FakeOutbox, EndpointCounters]:
    tel, out, counters = wired(fleet)
    return CommandHandlers(fleet, 0, ORIGIN, tel, out, counters), out, counters


def run(ch: CommandHandlers, command: int, *p: float, frame: int | None = None) -> tuple:
    q = [float(v) for v in p] + [0.0] * (7 - len(p))
    params = (q[0], q[1], q[2], q[3], q[4], q[5], q[6])
    result, reason, _ = ch.execute(command, params, frame, None, GCS)
    return result, reason


def test_kind_is_asked_before_the_arguments() -> None:
    rover, _, _ = commands_for(ugv_fleet())
    plane, _, _ = commands_for(uav_fleet())
    takeoff_inf = (0, 0, 0, 0, 0, 0, math.inf)
    assert run(rover, mavlink.MAV_CMD_NAV_TAKEOFF, *takeoff_inf) == (
        UNSUPPORTED,
        "rovers cannot take off",
    )
    assert run(plane, mavlink.MAV_CMD_NAV_TAKEOFF, *takeoff_inf) == (
        DENIED,
        "takeoff altitude not finite",
    )
    land_bad = (0, 0, 0, 0, 91.0, 8.0)
    assert run(rover, mavlink.MAV_CMD_NAV_LAND, *land_bad) == (UNSUPPORTED, "rovers cannot land")
    assert run(plane, mavlink.MAV_CMD_NAV_LAND, *land_bad) == (DENIED, "land latitude out of range")


def test_commands_reach_the_fleet() -> None:
    fleet = ugv_fleet()
    ch, _, _ = commands_for(fleet)
    assert run(ch, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.5)[0] == DENIED
    assert run(ch, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == (ACCEPTED, "")
    assert fleet.armed[0] and not fleet.armed[1]
    assert run(ch, mavlink.MAV_CMD_DO_SET_MODE, 1, 6, 0) == (ACCEPTED, "")
    assert fleet.mode[0] == OFFBOARD
    assert run(ch, mavlink.MAV_CMD_DO_SET_MODE, 1, 9, 0)[0] == DENIED
    assert run(ch, mavlink.MAV_CMD_DO_CHANGE_SPEED, 0, 2.5) == (ACCEPTED, "")
    assert fleet.cruise_speed_m_s[0] == 2.5
    assert run(ch, mavlink.MAV_CMD_DO_SET_HOME, 0, 0, 0, 0, ORIGIN.lat_deg, ORIGIN.lon_deg) == (
        ACCEPTED,
        "",
    )
    assert np.allclose(fleet.home_ned_m[0], 0.0, atol=1e-6)
    assert run(ch, mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, 3)[0] == DENIED
    assert run(ch, 12345) == (UNSUPPORTED, "")


def test_command_ack_comes_first_then_reason_then_reply() -> None:
    ch, out, counters = commands_for(ugv_fleet())
    att = mavlink.MAVLINK_MSG_ID_ATTITUDE
    ch.on_command_long(
        from_gcs(mavlink.MAVLink_command_long_message(1, 1, 511, 0, att, 250_000, 0, 0, 0, 0, 0)),
        GCS,
    )
    ch.on_command_long(
        from_gcs(mavlink.MAVLink_command_long_message(1, 1, 510, 0, att, 0, 0, 0, 0, 0, 0)), GCS
    )
    kinds = [(m.get_type(), getattr(m, "command", None)) for m, _ in out.messages()]
    assert kinds == [("COMMAND_ACK", 511), ("COMMAND_ACK", 510), ("MESSAGE_INTERVAL", None)]
    assert out.messages("MESSAGE_INTERVAL")[0][0].interval_us == 250_000
    ch.on_command_long(
        from_gcs(mavlink.MAVLink_command_long_message(1, 1, 400, 0, 0.5, 0, 0, 0, 0, 0, 0)), GCS
    )
    assert out.texts[-1] == ("arm param1 0.5 must be 0 or 1", mavlink.MAV_SEVERITY_WARNING, GCS)
    assert (counters.commands, counters.commands_denied) == (3, 1)


# ---- setpoints -----------------------------------------------------------------------------------
def test_setpoints_validate_and_respect_the_kind() -> None:
    rover, plane = ugv_fleet(), uav_fleet()
    _, out, counters = wired(rover)
    sp_rover = SetpointHandlers(rover, 0, ORIGIN, out, counters)
    sp_plane = SetpointHandlers(plane, 0, ORIGIN, out, counters)
    seq = mavlink.MAVLink_swarm_accel_sequence_message(
        1, 1, 1_000_000, 4, 100, 2, [0.5] * 8, [0.1] * 8
    )
    sp_plane.on_accel_sequence(from_gcs(seq), GCS)
    follow = mavlink.MAVLink_follow_target_message(
        0, 0, 473980000, 85460000, 500.0, [0] * 3, [0] * 3, [1, 0, 0, 0], [0] * 3, [0] * 3, 0
    )
    sp_rover.on_follow_target(from_gcs(follow), GCS)
    assert (counters.rx_unhandled, counters.setpoints_rejected) == (2, 0)
    sp_rover.on_accel_sequence(from_gcs(seq), GCS)
    assert rover.buffer.has_plans()[0]
    bad = mavlink.MAVLink_swarm_accel_sequence_message(1, 1, 0, 5, 100, 9, [0.5] * 8, [0.1] * 8)
    sp_rover.on_accel_sequence(from_gcs(bad), GCS)
    local = mavlink.MAVLink_set_position_target_local_ned_message(
        0, 1, 1, 1, 0b110111000111, 0, 0, 0, 2.0, 1.0, 0, 0, 0, 0, 0, 0
    )
    sp_rover.on_local(from_gcs(local), GCS)
    assert rover.sp_vel_ned_m_s[0].tolist() == [2.0, 1.0, 0.0]
    far = mavlink.MAVLink_set_position_target_local_ned_message(
        0, 1, 1, 1, 0b110111000111, 0, 0, 0, 5000, 0, 0, 0, 0, 0, 0, 0
    )
    sp_rover.on_local(from_gcs(far), GCS)
    assert counters.setpoints_rejected == 2
    assert [t for t, _, _ in out.texts] == [
        "setpoint ignored: sequence count 9 / dt_ms 100 invalid",
        "setpoint ignored: value out of range",
    ]


# ---- parameters ----------------------------------------------------------------------------------
@pytest.mark.parametrize("specs", [UAV_PARAMS, UGV_PARAMS])
def test_param_list_read_and_set(specs: tuple) -> None:
    fleet = uav_fleet() if specs is UAV_PARAMS else ugv_fleet()
    tel, out, _ = wired(fleet)
    table = ParamTable(specs, fleet, 0, 1)
    pp = ParamProtocol(table, VehicleLink(tel.link, 0), LinkServices(ORIGIN).param_packer, out)
    pp.on_request_list(from_gcs(mavlink.MAVLink_param_request_list_message(1, 1)), GCS)
    values = out.messages("PARAM_VALUE")
    assert [m.param_index for m, _ in values] == list(range(len(table)))
    assert len(out.sent) == math.ceil(len(table) / FRAMES_PER_DATAGRAM)
    assert values[-1][0].param_id == "SYSID_THISMAV" and values[-1][0].param_value == 1.0
    out.sent.clear()
    pp.on_set(from_gcs(mavlink.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", 2.0, 9)), PEER)
    assert [(m.param_value, addr) for m, addr in out.messages("PARAM_VALUE")] == [
        (2.0, PEER),
        (2.0, GCS),
    ]
    assert fleet.offboard_loss_s[0] == 2.0
    out.sent.clear()
    pp.on_set(from_gcs(mavlink.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", 1e9, 9)), PEER)
    assert [addr for _, addr in out.messages("PARAM_VALUE")] == [
        PEER
    ]  # refused: no echo to the GCS
    assert out.texts[-1][0].startswith("COM_OF_LOSS_T=1000000000.0 outside")

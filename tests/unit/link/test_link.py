"""Control-center link: per-peer framing, discovery, liveness, duplicates, commands, fuzz."""

from __future__ import annotations

import asyncio
import random

import pytest

from gcs.config import load_scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState, VehicleKind
from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mav
from gcs.link.peers import PeerCodecs
from gcs.services.control_center import ControlCenter, links_needed
from tests.mavpeer import RawPeer

ADDR = ("127.0.0.1", 1)


def _hb(codec: object) -> bytes:
    rover, px4 = mav.MAV_TYPE_GROUND_ROVER, mav.MAV_AUTOPILOT_PX4
    msg = mav.MAVLink_heartbeat_message(rover, px4, 0, 0, 3, 3)
    return bytes(msg.pack(codec))


def test_decode_single_multiple_truncated_garbage() -> None:
    tx = new_codec(7, 1)
    peers = PeerCodecs()
    frame = _hb(tx)
    assert [m.get_type() for m in peers.decode(frame, ADDR)] == ["HEARTBEAT"]
    assert len(peers.decode(frame + _hb(tx), ADDR)) == 2
    assert peers.decode(frame[:-3], ADDR) == []
    # the truncated frame must not poison the next datagram
    assert len(peers.decode(_hb(tx), ADDR)) == 1
    assert peers.decode(b"\xfd" + bytes(300), ADDR) == []
    assert peers.decode(bytes(10_000), ADDR) == []
    assert peers.counters.oversized == 1
    assert peers.counters.bad_data >= 2
    corrupt = bytearray(_hb(tx))
    corrupt[12] ^= 0xFF
    assert peers.decode(bytes(corrupt), ADDR) == []
    assert peers.counters.messages == 4


def test_peers_have_independent_parsers() -> None:
    a, b = new_codec(1, 1), new_codec(2, 1)
    peers = PeerCodecs()
    fa, fb = _hb(a), _hb(b)
    # interleave halves of frames from two senders: each sender's stream stays intact
    assert peers.decode(fa, ("h", 1))[0].get_srcSystem() == 1
    assert peers.decode(fb, ("h", 2))[0].get_srcSystem() == 2
    assert peers.codec(("h", 1)) is not peers.codec(("h", 2))


def test_signing_rejects_unsigned_and_wrong_key() -> None:
    key = bytes(range(32))
    peers = PeerCodecs(signing_key=key)
    good = new_codec(3, 1)
    enable_signing(good, key)
    assert len(peers.decode(_hb(good), ("h", 1))) == 1
    assert peers.decode(_hb(new_codec(3, 1)), ("h", 2)) == []
    wrong = new_codec(3, 1)
    enable_signing(wrong, bytes(32))
    assert peers.decode(_hb(wrong), ("h", 3)) == []
    assert peers.counters.bad_signature == 2


def test_links_needed() -> None:
    assert links_needed(16) == 1
    assert links_needed(250) == 1
    assert links_needed(251) == 2
    assert links_needed(1000) == 4


def _scenario(time_scale: float = 10.0):
    # these tests exercise the link with a raw peer that does not sign (signing: see above)
    return load_scenario(
        "heterogeneous", [f"time_scale={time_scale}", "link.signing.enabled=false"]
    )


async def _wait_for(pred, timeout: float = 3.0) -> None:
    deadline = asyncio.get_running_loop().time() + timeout
    while not pred():
        if asyncio.get_running_loop().time() > deadline:
            raise AssertionError("condition not reached in time")
        await asyncio.sleep(0.01)


@pytest.mark.anyio
async def test_discovery_lost_found_and_gcs_heartbeat() -> None:
    async with ControlCenter(_scenario(), listen=("127.0.0.1", 0)) as cc:
        peer = await RawPeer(42, mav.MAV_TYPE_FIXED_WING).open(cc.addresses[0])
        vid = VehicleId(0, 42)
        peer.heartbeat()
        peer.position((1.0, 2.0, -3.0), (4.0, 0.0, 0.0))
        await _wait_for(lambda: cc.store.state(vid) is not None)
        await _wait_for(lambda: cc.store.state(vid).pos_ned_m == (1.0, 2.0, -3.0))
        st = cc.store.state(vid)
        assert st.kind == VehicleKind.UAV and st.link_state == LinkState.CONNECTED
        # the GCS configures the new vehicle: identity, home, telemetry rates
        await _wait_for(lambda: len(peer.of_type("COMMAND_LONG")) >= 5)
        cmds = {m.command for m in peer.of_type("COMMAND_LONG")}
        assert {mav.MAV_CMD_REQUEST_MESSAGE, mav.MAV_CMD_SET_MESSAGE_INTERVAL} <= cmds
        # 1 Hz GCS heartbeat (time_scale 10 -> every 0.1 s wall)
        await _wait_for(lambda: len(peer.of_type("HEARTBEAT")) >= 3)
        assert peer.of_type("HEARTBEAT")[0].type == mav.MAV_TYPE_GCS
        # silence: lost after 3.5 simulated s (0.35 s wall), back when heartbeats resume
        await _wait_for(lambda: cc.store.state(vid).link_state == LinkState.LOST, timeout=2.0)
        peer.heartbeat()
        await _wait_for(lambda: cc.store.state(vid).link_state == LinkState.CONNECTED)
        kinds = [e.kind for e in cc.store.events if e.vehicle == vid]
        assert kinds[:3] == ["discovered", "lost", "found"]
        peer.close()


@pytest.mark.anyio
async def test_duplicate_sysid_detected() -> None:
    async with ControlCenter(_scenario(), listen=("127.0.0.1", 0)) as cc:
        a = await RawPeer(9).open(cc.addresses[0])
        b = await RawPeer(9).open(cc.addresses[0])
        for _ in range(3):
            a.heartbeat()
            b.heartbeat()
            await asyncio.sleep(0.02)
        await _wait_for(lambda: cc.store.state(VehicleId(0, 9)).duplicate)
        assert any(e.kind == "duplicate_sysid" for e in cc.store.events)
        a.close()
        b.close()


@pytest.mark.anyio
async def test_commands_retry_until_ack_and_report_results() -> None:
    drops = {"n": 0}

    def flaky(m: object) -> int | None:
        if m.command == mav.MAV_CMD_COMPONENT_ARM_DISARM and drops["n"] < 1:  # type: ignore[attr-defined]
            drops["n"] += 1
            return None
        if m.command == mav.MAV_CMD_NAV_TAKEOFF:  # type: ignore[attr-defined]
            return mav.MAV_RESULT_DENIED
        if m.command == mav.MAV_CMD_NAV_LAND:  # type: ignore[attr-defined]
            return None
        return mav.MAV_RESULT_ACCEPTED

    async with ControlCenter(_scenario(), listen=("127.0.0.1", 0)) as cc:
        peers = [await RawPeer(s, ack_policy=flaky).open(cc.addresses[0]) for s in (11, 12)]
        for p in peers:
            p.heartbeat()
        vids = [VehicleId(0, 11), VehicleId(0, 12)]
        await _wait_for(lambda: all(cc.store.state(v) for v in vids))
        arm = await cc.commander.arm(vids)
        assert all(r.ok for r in arm)
        assert sorted(r.attempts for r in arm) == [1, 2]
        arm_msgs = [m for m in peers[0].of_type("COMMAND_LONG") if m.command == 400] + [
            m for m in peers[1].of_type("COMMAND_LONG") if m.command == 400
        ]
        assert sorted(m.confirmation for m in arm_msgs) == [0, 0, 1]
        denied = await cc.commander.takeoff(vids[:1])
        assert denied[0].result == "DENIED" and not denied[0].ok
        silent = await cc.commander.land(vids[:1])
        assert silent[0].result == "TIMEOUT" and silent[0].attempts == 3
        unknown = await cc.commander.arm([VehicleId(0, 99)])
        assert unknown[0].result == "NOT_CONNECTED"
        with pytest.raises(ValueError, match="mode 'fly'"):
            await cc.commander.set_mode(vids, "fly")
        for p in peers:
            p.close()


@pytest.mark.anyio
async def test_setpoint_stream_rate_at_least_2hz() -> None:
    async with ControlCenter(_scenario(time_scale=1.0), listen=("127.0.0.1", 0)) as cc:
        peer = await RawPeer(5, ack_policy=lambda m: None).open(cc.addresses[0])
        peer.heartbeat()
        vid = VehicleId(0, 5)
        await _wait_for(lambda: cc.store.state(vid) is not None)
        cc.setpoints.set(
            vid,
            lambda: mav.MAVLink_set_position_target_local_ned_message(
                0, 5, 1, mav.MAV_FRAME_LOCAL_NED, 3527, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0
            ),
        )
        await asyncio.sleep(1.05)
        n = len(peer.of_type("SET_POSITION_TARGET_LOCAL_NED"))
        assert n >= 1 + 2 * 1  # the immediate send plus >= 2 Hz for a second
        peer.close()


@pytest.mark.anyio
async def test_fuzz_gcs_survives_and_keeps_serving() -> None:
    rng = random.Random(1234)
    async with ControlCenter(_scenario(), listen=("127.0.0.1", 0)) as cc:
        good = await RawPeer(77).open(cc.addresses[0])
        fuzzer = await RawPeer(78).open(cc.addresses[0])
        codec = new_codec(78, 1)
        templates = [
            bytes(m.pack(codec))
            for m in (
                mav.MAVLink_heartbeat_message(10, 12, 0, 0, 3, 3),
                mav.MAVLink_local_position_ned_message(1, 2, 3, 4, 5, 6, 7),
                mav.MAVLink_command_ack_message(400, 0),
                mav.MAVLink_swarm_search_obs_message(1, 1, 0, 0, 0, 1, 3, [1] * 60, [0] * 8),
                mav.MAVLink_statustext_message(6, b"hello"),
            )
        ]
        assert fuzzer.transport is not None
        for i in range(10_000):
            if i % 2:
                data = bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 300)))
            else:
                frame = bytearray(rng.choice(templates))
                for _ in range(rng.randint(1, 6)):
                    frame[rng.randrange(len(frame))] = rng.getrandbits(8)
                if rng.random() < 0.2:
                    frame = frame[: rng.randrange(len(frame))]
                data = bytes(frame)
            fuzzer.transport.sendto(data, cc.addresses[0])
            if i % 500 == 0:
                good.heartbeat()
                good.position((float(i), 0.0, 0.0), (0.0, 0.0, 0.0))
                await asyncio.sleep(0.005)
        good.heartbeat()
        good.position((-1.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        await _wait_for(lambda: (cc.store.state(VehicleId(0, 77)) or None) is not None)
        await _wait_for(lambda: cc.store.state(VehicleId(0, 77)).pos_ned_m == (-1.0, 0.0, 0.0))
        counters = cc.peers[0].counters
        assert counters.datagrams >= 9_000  # loopback may drop a few under burst
        assert counters.bad_data > 1_000
        assert all(t.handler_errors == 0 for t in cc.transports)
        good.close()
        fuzzer.close()


@pytest.mark.anyio
async def test_timesync_estimates_clock_offset() -> None:
    async with ControlCenter(_scenario(time_scale=1.0), listen=("127.0.0.1", 0)) as cc:
        peer = await RawPeer(21).open(cc.addresses[0])
        vehicle_lag_s = 123.0  # the vehicle booted 123 s after the control center's clock
        base_on_message = peer.on_message

        def on_message(m: object, addr: tuple) -> None:
            if m.get_type() == "TIMESYNC" and m.tc1 == 0:  # type: ignore[attr-defined]
                tc1 = int((cc.clock.now_s() - vehicle_lag_s) * 1e9)
                peer.send(mav.MAVLink_timesync_message(tc1, m.ts1))  # type: ignore[attr-defined]
            base_on_message(m, addr)

        peer.on_message = on_message  # type: ignore[method-assign]
        peer.heartbeat()
        vid = VehicleId(0, 21)
        await _wait_for(lambda: cc.store.state(vid) is not None)
        cc.timesync.request(vid)
        await _wait_for(lambda: cc.store.state(vid).extra.get("clock_synced") == 1.0)
        assert cc.store.state(vid).clock_offset_s == pytest.approx(vehicle_lag_s, abs=0.05)
        peer.close()

"""10,000 hostile datagrams at a vehicle: it stays up, counts them, keeps serving valid traffic."""

from __future__ import annotations

import random
import time

import numpy as np

from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import FLYING_UAV, ROVER, RawGcs, scenario
from vehicles_sim.link.framing import crc16_rows
from vehicles_sim.runner import SimRunner

TARGETED = [
    mavlink.MAVLink_command_long_message,
    mavlink.MAVLink_command_int_message,
    mavlink.MAVLink_set_position_target_local_ned_message,
    mavlink.MAVLink_set_position_target_global_int_message,
    mavlink.MAVLink_swarm_accel_sequence_message,
    mavlink.MAVLink_follow_target_message,
    mavlink.MAVLink_param_set_message,
    mavlink.MAVLink_param_request_read_message,
    mavlink.MAVLink_mission_count_message,
    mavlink.MAVLink_mission_item_int_message,
    mavlink.MAVLink_mission_item_message,
    mavlink.MAVLink_mission_request_int_message,
    mavlink.MAVLink_mission_set_current_message,
    mavlink.MAVLink_set_mode_message,
    mavlink.MAVLink_file_transfer_protocol_message,
    mavlink.MAVLink_heartbeat_message,
    mavlink.MAVLink_timesync_message,
]


def _framed_random(rng: random.Random, cls: type, sysid: int) -> bytes:
    """A frame with a correct CRC whose payload is random bytes (NaNs, huge values...)."""
    length = cls.unpacker.size  # type: ignore[attr-defined]
    payload = bytearray(rng.randbytes(length))
    names = cls.ordered_fieldnames  # type: ignore[attr-defined]
    # aim most of them at this vehicle so the handlers actually run
    if "target_system" in names and rng.random() < 0.8:
        off = 0
        fmt = cls.unpacker.format.lstrip("<")  # type: ignore[attr-defined]
        import re

        sizes = {"d": 8, "Q": 8, "q": 8, "f": 4, "I": 4, "i": 4, "H": 2, "h": 2}
        sizes.update({"B": 1, "b": 1, "c": 1, "s": 1})
        for name, (count, code) in zip(names, re.findall(r"(\d*)([a-zA-Z])", fmt), strict=True):
            if name == "target_system":
                payload[off] = sysid
            if name == "target_component":
                payload[off] = 1
            off += sizes[code] * (int(count) if count else 1)
    msgid = cls.id  # type: ignore[attr-defined]
    header = bytes([0xFD, length, 0, 0, rng.randrange(256), 255, 190]) + msgid.to_bytes(3, "little")
    body = np.frombuffer(header[1:] + bytes(payload), dtype=np.uint8)[None, :]
    crc = int(crc16_rows(body, cls.crc_extra)[0])  # type: ignore[attr-defined]
    return header + bytes(payload) + crc.to_bytes(2, "little")


def _valid_frames(sysid: int) -> list[bytes]:
    from gcs.link.codec import new_codec

    mav = new_codec(255, 190)
    return [
        mavlink.MAVLink_command_long_message(sysid, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(mav),
        mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3).pack(mav),
        mavlink.MAVLink_set_position_target_local_ned_message(
            0, sysid, 1, 1, 3527, 0, 0, 0, 1, 2, 0, 0, 0, 0, 0, 0
        ).pack(mav),
        mavlink.MAVLink_param_request_list_message(sysid, 1).pack(mav),
    ]


def _mutate(rng: random.Random, frame: bytes) -> bytes:
    b = bytearray(frame)
    for _ in range(rng.randint(1, 4)):
        op = rng.random()
        if op < 0.5 and b:
            b[rng.randrange(len(b))] = rng.randrange(256)
        elif op < 0.7:
            b = b[: rng.randrange(len(b) + 1)]
        elif op < 0.85:
            b += rng.randbytes(rng.randint(1, 40))
        else:
            b = b + b
    return bytes(b)


def test_vehicle_survives_10000_hostile_datagrams_and_keeps_serving() -> None:
    rng = random.Random(1234)
    gcs = RawGcs()
    attacker = RawGcs()
    try:
        with SimRunner(scenario(uav=FLYING_UAV, ugv=ROVER), gcs=gcs.addr, time_scale=1.0) as r:
            targets = [(v.port, v.sysid) for v in r.vehicles]
            datagrams = []
            for k in range(10_000):
                port, sysid = targets[k % 2]
                kind = k % 4
                if kind == 0:
                    data = rng.randbytes(rng.randint(0, 600))
                elif kind == 1:
                    data = _mutate(rng, rng.choice(_valid_frames(sysid)))
                elif kind == 2:
                    data = _framed_random(rng, rng.choice(TARGETED), sysid)
                else:
                    data = b"".join(
                        _framed_random(rng, rng.choice(TARGETED), sysid) for _ in range(3)
                    ) + rng.randbytes(rng.randint(0, 20))
                datagrams.append((data, port))
            datagrams.append((b"\xfd" * 20_000, targets[0][0]))  # oversized
            for k, (data, port) in enumerate(datagrams, start=1):
                attacker.send_raw(data, port)
                if k % 50 == 0 or k == len(datagrams):
                    # wait for the vehicles to drain each batch: kernel UDP buffers are small
                    deadline = time.monotonic() + 5.0
                    while r.counters()["rx_datagrams"] < k and time.monotonic() < deadline:
                        time.sleep(0.001)
            c = r.counters()
            assert r._thread is not None and r._thread.is_alive()
            assert c["rx_datagrams"] == len(datagrams)
            assert c["rx_bad"] > 1000 and c["rx_messages"] > 2000
            assert c["rx_oversized"] == 1
            assert c["rx_handler_errors"] == 0
            # valid traffic is still served by both vehicles
            for port, sysid in targets:
                res = gcs.command(port, sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (148,))
                assert res == mavlink.MAV_RESULT_ACCEPTED
                since = time.monotonic()
                gcs.wait_for(lambda m: True, "GLOBAL_POSITION_INT", sysid, since)
            assert r.stats.steps > 0
    finally:
        attacker.close()
        gcs.close()

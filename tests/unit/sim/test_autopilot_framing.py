"""Vectorized telemetry framing is byte-identical to pymavlink and parses with our codec."""

from __future__ import annotations

import numpy as np

from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.link.framing import VectorPacker, crc16_rows, sign_frame


def test_crc_matches_pymavlink_x25() -> None:
    rng = np.random.default_rng(1)
    data = rng.integers(0, 256, size=(50, 37), dtype=np.uint8)
    ours = crc16_rows(data, 104)
    for row, crc in zip(data, ours, strict=True):
        ref = mavlink.x25crc(bytes(row))
        ref.accumulate(bytes([104]))
        assert ref.crc == int(crc)


def test_frames_identical_to_pymavlink_pack_including_truncation() -> None:
    rng = np.random.default_rng(2)
    n = 40
    cols = {
        "time_boot_ms": rng.integers(0, 2**31, n),
        "lat": rng.integers(-(2**30), 2**30, n),
        "lon": rng.integers(-(2**30), 2**30, n),
        "alt": rng.integers(-1000, 10**6, n),
        "relative_alt": rng.integers(-1000, 10**6, n),
        "vx": rng.integers(-3000, 3000, n),
        "vy": rng.integers(-3000, 3000, n),
        "vz": rng.integers(-3000, 3000, n),
        "hdg": np.where(rng.random(n) < 0.5, 0, rng.integers(0, 36000, n)),  # trailing zeros
    }
    seq = rng.integers(0, 256, n)
    sysid = rng.integers(1, 256, n)
    frames = VectorPacker(mavlink.MAVLink_global_position_int_message).pack(cols, seq, sysid, 1)
    for k in range(n):
        mav = new_codec(int(sysid[k]), 1)
        mav.seq = int(seq[k])
        msg = mavlink.MAVLink_global_position_int_message(*(int(cols[f][k]) for f in cols))
        assert frames[k] == msg.pack(mav)
        parsed = new_codec(255, 190).parse_buffer(frames[k])
        assert parsed and parsed[0].get_type() == "GLOBAL_POSITION_INT"
        assert parsed[0].lat == cols["lat"][k]


def test_array_and_string_fields_and_all_zero_payload() -> None:
    packer = VectorPacker(mavlink.MAVLink_swarm_sequence_status_message)
    frames = packer.pack({}, np.array([7]), np.array([101]), 1)
    mav = new_codec(101, 1)
    mav.seq = 7
    assert frames[0] == mavlink.MAVLink_swarm_sequence_status_message(0, 0, 0, 0, 0, 0).pack(mav)
    pv = VectorPacker(mavlink.MAVLink_param_value_message)
    frames = pv.pack(
        {"param_id": [b"FW_AIRSPD_MIN"], "param_value": [100.0], "param_type": 9},
        np.array([3]),
        np.array([5]),
        1,
    )
    msg = new_codec(1, 1).parse_buffer(frames[0])[0]
    assert msg.param_id == "FW_AIRSPD_MIN" and msg.param_value == 100.0


def test_signed_frames_verify_with_the_codec() -> None:
    key = bytes(range(32))
    packer = VectorPacker(mavlink.MAVLink_attitude_message)
    frames = packer.pack(
        {"time_boot_ms": [10, 20], "roll": [0.1, 0.2], "yaw": [1.0, 2.0]},
        np.array([0, 1]),
        np.array([9, 9]),
        1,
        signed=True,
    )
    rx = new_codec(255, 190)
    enable_signing(rx, key, sign_outgoing=False)
    good = [sign_frame(f, key, 0, 1000 + k) for k, f in enumerate(frames)]
    msgs = rx.parse_buffer(b"".join(good))
    assert [m.get_type() for m in msgs] == ["ATTITUDE", "ATTITUDE"]
    forged = sign_frame(frames[0], bytes(32), 0, 5000)
    bad = rx.parse_buffer(forged)
    assert bad and bad[0].get_type() == "BAD_DATA"

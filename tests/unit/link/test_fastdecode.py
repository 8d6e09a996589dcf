"""The lean telemetry decoder agrees with pymavlink frame by frame, signing included."""

from __future__ import annotations

import random

import pytest

from gcs.link.codec import enable_signing, new_codec, pack
from gcs.link.dialect import swarmgcs as mav
from gcs.link.fastdecode import _HOT, decode_fast


def _random_message(cls: type, rng: random.Random) -> object:
    args = []
    for fmt, _name in zip(cls.fieldtypes, cls.fieldnames, strict=True):
        if fmt in ("float", "double"):
            args.append(rng.uniform(-1e4, 1e4))
        elif fmt.startswith("int"):
            bits = int(fmt[3:-2])
            args.append(rng.randint(-(2 ** (bits - 1)), 2 ** (bits - 1) - 1))
        else:
            bits = int(fmt[4:-2])
            args.append(0 if rng.random() < 0.3 else rng.randint(0, 2**bits - 1))
    return cls(*args)


@pytest.mark.parametrize("signed", [False, True])
def test_matches_pymavlink(signed: bool) -> None:
    rng = random.Random(7)
    key = bytes(range(32))
    tx = new_codec(3, 1)
    rx_fast, rx_ref = new_codec(255, 190), new_codec(255, 190)
    if signed:
        for c in (tx, rx_fast, rx_ref):
            enable_signing(c, key)
    for _ in range(2000):
        cls = rng.choice(_HOT)
        frame = pack(tx, _random_message(cls, rng))
        fast = decode_fast(rx_fast, frame)
        ref = rx_ref.decode(bytearray(frame))
        assert fast is not None
        assert fast.to_dict() == ref.to_dict()
        assert fast.get_srcSystem() == 3 and fast._header.seq == ref._header.seq
    assert rx_fast.signing.goodsig_count == rx_ref.signing.goodsig_count


def test_rejects_what_pymavlink_rejects() -> None:
    key = bytes(range(32))
    tx = new_codec(3, 1)
    frame = bytearray(pack(tx, mav.MAVLink_attitude_message(1, 0.1, 0.2, 0.3, 0, 0, 0)))
    frame[12] ^= 0x55
    with pytest.raises(mav.MAVError, match="CRC"):
        decode_fast(new_codec(255, 190), bytes(frame))
    # unsigned frame to a signing receiver
    rx = new_codec(255, 190)
    enable_signing(rx, key)
    with pytest.raises(mav.MAVError, match="signature"):
        decode_fast(rx, pack(tx, mav.MAVLink_attitude_message(1, 0, 0, 0, 0, 0, 0)))
    # wrong key
    bad = new_codec(3, 1)
    enable_signing(bad, bytes(32))
    with pytest.raises(mav.MAVError, match="signature"):
        decode_fast(rx, pack(bad, mav.MAVLink_attitude_message(1, 0, 0, 0, 0, 0, 0)))
    # replay of an accepted signed frame
    good = new_codec(3, 1)
    enable_signing(good, key)
    signed = pack(good, mav.MAVLink_attitude_message(1, 0, 0, 0, 0, 0, 0))
    assert decode_fast(rx, signed) is not None
    with pytest.raises(mav.MAVError, match="signature"):
        decode_fast(rx, signed)


def test_cold_types_fall_back() -> None:
    frame = pack(new_codec(3, 1), mav.MAVLink_statustext_message(6, b"hi"))
    assert decode_fast(new_codec(255, 190), frame) is None


def test_pack_advances_sequence() -> None:
    tx = new_codec(3, 1)
    seqs = [pack(tx, mav.MAVLink_heartbeat_message(1, 12, 0, 0, 3, 3))[4] for _ in range(300)]
    assert seqs[:3] == [0, 1, 2] and seqs[256] == 0

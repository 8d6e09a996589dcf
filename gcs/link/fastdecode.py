"""A lean decoder for the high-rate telemetry frames (the control center's hot path).

pymavlink's `MAVLink.decode` is general (MAVLink 1, arrays, strings, every corner case) and
costs ~11 us a frame; at 50k frames/s that is most of a core. For MAVLink 2 frames of the few
array-free messages that make up telemetry, this does the same checks (length, CRC with
crc_extra, signature with the codec's signing state and timestamp rules) and builds the same
pymavlink message object, in about half the time. Anything else returns None and goes through
pymavlink. Behaviour is checked against pymavlink frame by frame in tests/unit/test_fastdecode.py.
"""

from __future__ import annotations

import hashlib
import struct
from typing import Any

from gcs.link.codec import MAVLink, MAVLinkMessage
from gcs.link.dialect import swarmgcs as dialect

_HOT = (
    dialect.MAVLink_heartbeat_message,
    dialect.MAVLink_local_position_ned_message,
    dialect.MAVLink_global_position_int_message,
    dialect.MAVLink_attitude_message,
    dialect.MAVLink_sys_status_message,
    dialect.MAVLink_extended_sys_state_message,
    dialect.MAVLink_command_ack_message,
    dialect.MAVLink_swarm_sequence_status_message,
    dialect.MAVLink_vfr_hud_message,
    dialect.MAVLink_timesync_message,
)
_crc16 = dialect.mcrf4xx
_header = dialect.MAVLink_header


def _template(cls: Any) -> dict[str, object]:
    """The attributes pymavlink's constructors set, minus the fields (set per message)."""
    proto = cls(*([0] * len(cls.fieldnames)))
    base = dict(proto.__dict__)
    for name in cls.fieldnames:
        base.pop(name, None)
    return base


def _spec(cls: Any) -> tuple[Any, struct.Struct, tuple[int, ...], bytes, tuple[str, ...], dict]:
    assert sum(cls.lengths) == len(cls.lengths), f"{cls} has arrays"
    names = tuple(cls.fieldnames[i] for i in range(len(cls.fieldnames)))
    return cls, cls.unpacker, tuple(cls.orders), bytes([cls.crc_extra]), names, _template(cls)


_SPECS = {cls.id: _spec(cls) for cls in _HOT}
_new = object.__new__
_SIG_TS = struct.Struct("<IH")


def decode_fast(mav: MAVLink, data: bytes) -> MAVLinkMessage | None:
    """Decode one complete MAVLink 2 frame of a hot type; None means 'use pymavlink'.

    Raises dialect.MAVError for frames pymavlink would also reject (bad CRC, bad signature).
    """
    if _crc16 is None:
        return None
    msgid = data[7] | (data[8] << 8) | (data[9] << 16)
    spec = _SPECS.get(msgid)
    if spec is None:
        return None
    cls, unpacker, orders, crc_extra, names, template = spec
    mlen = data[1]
    flags = data[2]
    end = 10 + mlen
    signed = flags & 1
    if _crc16(data[1:end] + crc_extra, 0xFFFF) != (data[end] | (data[end + 1] << 8)):
        raise dialect.MAVError(f"invalid MAVLink CRC in msgID {msgid}")
    src_sys, src_comp = data[5], data[6]
    signing = mav.signing
    if signing.secret_key is not None:
        ok = bool(signed) and _check_signature(mav, data, src_sys, src_comp)
        if signed:
            signing.sig_count += 1
            if ok:
                signing.goodsig_count += 1
            else:
                signing.badsig_count += 1
        if not ok:
            cb = signing.allow_unsigned_callback
            if cb is None or not cb(mav, msgid):
                signing.reject_count += 1
                raise dialect.MAVError("Invalid signature")
            signing.unsigned_count += 1
    size = unpacker.size
    payload = data[10:end]
    if mlen < size:
        payload = payload + bytes(size - mlen)
    elif mlen > size:
        payload = payload[:size]
    t = unpacker.unpack(payload)
    # Built without the constructor chain (two __init__ calls and a throw-away header): the
    # same attributes pymavlink's constructor sets, then the fields in declaration order.
    msg: Any = _new(cls)
    d = template.copy()
    d.update(zip(names, [t[i] for i in orders], strict=True))
    d["_header"] = _header(msgid, flags, data[3], mlen, data[4], src_sys, src_comp)
    d["_msgbuf"] = data
    d["_signed"] = bool(signed) and signing.secret_key is not None
    msg.__dict__ = d
    mav.total_packets_received += 1
    return msg


def _check_signature(mav: MAVLink, data: bytes, src_sys: int, src_comp: int) -> bool:
    """pymavlink's check_signature rules: per-stream increasing timestamps, sha256 truncated."""
    signing = mav.signing
    link_id = data[-13]
    lo, hi = _SIG_TS.unpack_from(data, len(data) - 12)
    timestamp = lo + (hi << 32)
    key = (link_id, src_sys, src_comp)
    last = signing.stream_timestamps.get(key)
    if last is not None:
        if timestamp <= last:
            return False
    elif timestamp + 6000 * 1000 < signing.timestamp:
        return False
    if signing.secret_key is None:
        return False
    if hashlib.sha256(signing.secret_key + data[:-6]).digest()[:6] != data[-6:]:
        return False
    signing.stream_timestamps[key] = timestamp
    signing.timestamp = max(signing.timestamp, timestamp)
    return True

"""Vectorized MAVLink 2 framing for hot telemetry: one numpy pass packs a message for N vehicles.

pymavlink's `pack` is pure Python per message, and one process streams telemetry for thousands
of vehicles: packing them one by one would cost a large share of a core. Here the payloads of
all due vehicles are filled as one structured array, the trailing-zero truncation and the
CRC-16/MCRF4XX (with the message's crc_extra) are computed column-wise with a lookup table, and
the frames come out byte-identical to pymavlink's (the tests check it). Signing is appended per
frame by `sign_frame` (SHA-256 has no vector form here).
"""

from __future__ import annotations

import hashlib
import re
import struct
from collections.abc import Callable, Mapping

import numpy as np

from gcs.link.dialect.swarmgcs import MAVLink_message

_NP_TYPES = {
    "d": "<f8",
    "Q": "<u8",
    "q": "<i8",
    "f": "<f4",
    "I": "<u4",
    "i": "<i4",
    "H": "<u2",
    "h": "<i2",
    "B": "u1",
    "b": "i1",
    "c": "S1",
}
MAVLINK_IFLAG_SIGNED = 0x01


def _crc_table() -> np.ndarray:
    x = np.arange(256, dtype=np.uint32)
    t = (x ^ (x << 4)) & 0xFF
    return ((t << 8) ^ (t << 3) ^ (t >> 4)).astype(np.uint32)


_CRC_TABLE = _crc_table()


_mcrf4xx: Callable[[bytes, int], int] | None
try:  # pymavlink's own fast path (a C extension) for few rows
    from fastcrc.crc16 import mcrf4xx as _mcrf4xx
except ImportError:  # pragma: no cover - pymavlink falls back the same way
    _mcrf4xx = None
VECTOR_CRC_MIN_ROWS = 48  # below this, one C call per row beats ~L numpy passes


def crc16_rows(data: np.ndarray, crc_extra: int) -> np.ndarray:
    """CRC-16/MCRF4XX of every row of an (m, L) uint8 array, then of `crc_extra`."""
    if _mcrf4xx is not None and data.shape[0] < VECTOR_CRC_MIN_ROWS:
        extra = bytes([crc_extra])
        raw = np.ascontiguousarray(data).tobytes()
        w = data.shape[1]
        return np.array(
            [
                _mcrf4xx(extra, _mcrf4xx(raw[k * w : (k + 1) * w], 0xFFFF))
                for k in range(data.shape[0])
            ],
            dtype=np.uint32,
        )
    crc = np.full(data.shape[0], 0xFFFF, dtype=np.uint32)
    cols = data.astype(np.uint32)
    for k in range(cols.shape[1]):
        crc = (crc >> 8) ^ _CRC_TABLE[(crc ^ cols[:, k]) & 0xFF]
    crc = (crc >> 8) ^ _CRC_TABLE[(crc ^ crc_extra) & 0xFF]
    return crc & 0xFFFF


def payload_dtype(msg_cls: type[MAVLink_message]) -> np.dtype:
    """The wire layout of a pymavlink message class as a packed numpy structured dtype."""
    fmt = msg_cls.unpacker.format
    tokens = re.findall(r"(\d*)([a-zA-Z])", fmt.lstrip("<"))
    names = msg_cls.ordered_fieldnames
    if len(tokens) != len(names):
        raise ValueError(f"{msg_cls.__name__}: cannot map format {fmt} onto {names}")
    fields: list[tuple] = []
    for name, (count, code) in zip(names, tokens, strict=True):
        n = int(count) if count else 1
        if code == "s":
            fields.append((name, f"S{n}"))
        elif n > 1:
            fields.append((name, _NP_TYPES[code], (n,)))
        else:
            fields.append((name, _NP_TYPES[code]))
    dt = np.dtype(fields)
    if dt.itemsize != msg_cls.unpacker.size:
        raise ValueError(f"{msg_cls.__name__}: dtype size {dt.itemsize} != wire size")
    return dt


class VectorPacker:
    """Packs one message type for many senders at once (MAVLink 2, optional signed flag)."""

    def __init__(self, msg_cls: type[MAVLink_message]) -> None:
        self.msg_cls = msg_cls
        self.dtype = payload_dtype(msg_cls)
        self.length = self.dtype.itemsize
        self.msgid = int(msg_cls.id)
        self.crc_extra = int(msg_cls.crc_extra)
        self.name = msg_cls.msgname

    def payloads(self, n: int, columns: Mapping[str, object]) -> np.ndarray:
        """(n, L) payload bytes from per-field columns (scalars broadcast; missing fields 0)."""
        rec = np.zeros(n, dtype=self.dtype)
        for key, value in columns.items():
            rec[key] = value
        return rec.view(np.uint8).reshape(n, self.length)

    def pack(
        self,
        columns: Mapping[str, object],
        seq: np.ndarray,
        sysid: np.ndarray,
        compid: int,
        signed: bool = False,
    ) -> list[bytes]:
        """One frame per row; `seq` and `sysid` are per-row. Signed frames need `sign_frame`."""
        n = int(np.asarray(seq).shape[0])
        if n == 0:
            return []
        payload = self.payloads(n, columns)
        nonzero = payload != 0
        last = self.length - np.argmax(nonzero[:, ::-1], axis=1)
        plen = np.where(nonzero.any(axis=1), last, 1)
        out: list[bytes] = [b""] * n
        seq_u8 = (np.asarray(seq) & 0xFF).astype(np.uint8)
        sys_u8 = np.asarray(sysid).astype(np.uint8)
        msgid = self.msgid.to_bytes(3, "little")
        for pl in np.unique(plen):
            pl = int(pl)
            rows = np.flatnonzero(plen == pl)
            m = rows.shape[0]
            buf = np.empty((m, 12 + pl), dtype=np.uint8)
            buf[:, 0] = 0xFD
            buf[:, 1] = pl
            buf[:, 2] = MAVLINK_IFLAG_SIGNED if signed else 0
            buf[:, 3] = 0
            buf[:, 4] = seq_u8[rows]
            buf[:, 5] = sys_u8[rows]
            buf[:, 6] = compid
            buf[:, 7], buf[:, 8], buf[:, 9] = msgid[0], msgid[1], msgid[2]
            buf[:, 10 : 10 + pl] = payload[rows, :pl]
            crc = crc16_rows(buf[:, 1 : 10 + pl], self.crc_extra)
            buf[:, 10 + pl] = crc & 0xFF
            buf[:, 11 + pl] = crc >> 8
            raw = buf.tobytes()
            w = 12 + pl
            for j, r in enumerate(rows.tolist()):
                out[r] = raw[j * w : (j + 1) * w]
        return out


_SIGN_TAIL = struct.Struct("<BQ")


def sign_frame(frame: bytes, key: bytes, link_id: int, timestamp: int) -> bytes:
    """Append the MAVLink 2 signature (link id, 48-bit timestamp, 6-byte SHA-256 digest)."""
    tail = _SIGN_TAIL.pack(link_id, timestamp)[:7]
    sig = hashlib.sha256(key + frame + tail).digest()[:6]
    return frame + tail + sig

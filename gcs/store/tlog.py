"""Telemetry logs (.tlog): what MAVProxy and QGroundControl write and read.

A .tlog is a sequence of [uint64 big-endian microseconds since the Unix epoch][one MAVLink
frame]. We log every frame of a link in both directions, one entry per frame (a datagram may
carry several). SETUP_SIGNING frames carry the secret key in clear: they are never written,
so no key ever reaches a log. pymavlink's mavlogdump.py reads these files.
"""

from __future__ import annotations

import struct
import time
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from gcs.link.dialect import swarmgcs as mav

_TS = struct.Struct(">Q")
STRIP_MSGIDS = frozenset({mav.MAVLINK_MSG_ID_SETUP_SIGNING})


def split_frames(data: bytes) -> list[bytes]:
    """The MAVLink 1/2 frames in a datagram (trailing junk is dropped)."""
    out = []
    i, n = 0, len(data)
    while i < n:
        magic = data[i]
        if magic == 0xFD and i + 10 <= n:
            size = 12 + data[i + 1] + (13 if data[i + 2] & 1 else 0)
        elif magic == 0xFE and i + 6 <= n:
            size = 8 + data[i + 1]
        else:
            break
        if i + size > n:
            break
        out.append(data[i : i + size])
        i += size
    return out


def frame_msgid(frame: bytes) -> int:
    """Message id of a frame."""
    if frame[0] == 0xFD:
        return frame[7] | (frame[8] << 8) | (frame[9] << 16)
    return frame[5]


class TlogWriter:
    """Appends frames with timestamps; flushes at most every flush_s (and on close)."""

    def __init__(self, path: str | Path, flush_s: float = 1.0) -> None:
        self.path = Path(path).expanduser()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh: BinaryIO | None = open(self.path, "ab")  # noqa: SIM115 - closed in close()
        self.flush_s = flush_s
        self._last_flush = time.monotonic()
        self.frames = 0
        self.stripped = 0

    def write(self, data: bytes, t_unix_us: int | None = None) -> None:
        """Log the frames of one datagram."""
        fh = self._fh
        if fh is None:
            return
        ts = _TS.pack(int(time.time() * 1e6) if t_unix_us is None else int(t_unix_us))
        for frame in split_frames(data):
            if frame_msgid(frame) in STRIP_MSGIDS:
                self.stripped += 1
                continue
            fh.write(ts)
            fh.write(frame)
            self.frames += 1
        now = time.monotonic()
        if now - self._last_flush >= self.flush_s:
            fh.flush()
            self._last_flush = now

    def close(self) -> None:
        """Flush and close."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def read_tlog(path: str | Path) -> Iterator[tuple[int, bytes]]:
    """(timestamp_us, frame) pairs; stops cleanly at a truncated tail."""
    data = Path(path).read_bytes()
    i, n = 0, len(data)
    while i + 8 < n:
        (ts,) = _TS.unpack_from(data, i)
        frames = split_frames(data[i + 8 : i + 8 + 280])
        if not frames:
            return
        yield ts, frames[0]
        i += 8 + len(frames[0])

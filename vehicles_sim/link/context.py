"""What a vehicle's MAVLink endpoint needs from outside itself, each piece with one owner.

`LinkServices` is per process: the netem delay queue, signing, the geographic origin, the
PARAM_VALUE packer and the registry of protocols waiting on a wall-clock deadline. The runner
builds it and hands it to every endpoint, so the link layer never reaches back into the runner.

`KindLinkState` is per vehicle kind and the only writer of each vehicle's MAVLink sequence
number and signing timestamp. The vectorized telemetry pass and single replies both draw from
it: a receiver would drop a frame whose signing timestamp does not increase, and counts gaps or
repeats in the sequence as loss.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any, Protocol

import numpy as np

from gcs.domain.frames import GeoOrigin
from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.link.framing import VectorPacker, sign_frame
from vehicles_sim.netem import DelayQueue

Address = tuple[str, int]
Clock = Callable[[], float]
AUTOPILOT_COMPONENT = mavlink.MAV_COMP_ID_AUTOPILOT1
SIGN_EPOCH_S = 1420070400  # MAVLink signing timestamps count 10 us units since 2015-01-01


def finite(*values: float) -> bool:
    """Every value is a finite int or float (MAVLink fields can carry NaN and inf)."""
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


@dataclass(slots=True)
class EndpointCounters:
    """What a vehicle has seen on its link (read by tests and the bench)."""

    rx_datagrams: int = 0
    rx_messages: int = 0
    rx_bad: int = 0
    rx_rejected: int = 0
    rx_unhandled: int = 0
    rx_not_for_me: int = 0
    rx_oversized: int = 0
    rx_handler_errors: int = 0
    setpoints_rejected: int = 0
    commands: int = 0
    commands_denied: int = 0
    tx_datagrams: int = 0
    tx_errors: int = 0

    def as_dict(self) -> dict[str, int]:
        """Plain dict copy."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


class Pollable(Protocol):
    """A protocol state machine with a wall-clock deadline (a mission upload)."""

    def poll(self, now_wall: float) -> None:
        """Act on an expired deadline; unregister when nothing is pending."""


class PollRegistry:
    """Who has a deadline pending, so the loop polls a handful of protocols, not every vehicle."""

    def __init__(self) -> None:
        self._items: dict[Pollable, None] = {}  # insertion-ordered set

    def __bool__(self) -> bool:
        return bool(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, item: object) -> bool:
        return item in self._items

    def add(self, item: Pollable) -> None:
        """Poll `item` until it discards itself."""
        self._items[item] = None

    def discard(self, item: Pollable) -> None:
        """Stop polling `item` (no error if absent)."""
        self._items.pop(item, None)

    def poll(self, now_wall: float) -> None:
        """Poll every registered item (each may discard itself meanwhile)."""
        for item in list(self._items):
            item.poll(now_wall)


def _param_packer() -> VectorPacker:
    return VectorPacker(mavlink.MAVLink_param_value_message)


@dataclass
class LinkServices:
    """Per process: what every endpoint shares."""

    origin: GeoOrigin
    signing_key: bytes | None = None
    allow_unsigned: bool = False
    delay: DelayQueue = field(default_factory=DelayQueue)
    polls: PollRegistry = field(default_factory=PollRegistry)
    param_packer: VectorPacker = field(default_factory=_param_packer)


class KindLinkState:
    """Identity and outgoing counters of every vehicle of one kind (arrays indexed by row)."""

    def __init__(
        self,
        sysid: np.ndarray,
        link: np.ndarray,
        key: bytes | None,
        sign_ts0: int | None = None,
    ) -> None:
        n = int(np.asarray(sysid).shape[0])
        self.sysid = np.asarray(sysid, dtype=np.int64)
        self.link_id = np.asarray(link, dtype=np.int64) & 0xFF
        self.key = key
        self.seq = np.zeros(n, dtype=np.int64)
        if sign_ts0 is None:
            sign_ts0 = int((time.time() - SIGN_EPOCH_S) * 1e5)
        self.sign_ts = np.full(n, sign_ts0, dtype=np.int64)

    @property
    def signed(self) -> bool:
        """True when every outgoing frame carries a signature."""
        return self.key is not None

    def next_seq(self, i: int, n: int = 1) -> int:
        """Reserve n consecutive sequence numbers of vehicle i; returns the first (one byte)."""
        first = int(self.seq[i])
        self.seq[i] = first + n
        return first & 0xFF

    def take_seqs(self, idx: np.ndarray) -> np.ndarray:
        """One sequence number for each of the (distinct) rows idx."""
        seqs = self.seq[idx]
        self.seq[idx] += 1
        return seqs

    def sign(self, i: int, frame: bytes) -> bytes:
        """Sign one frame (signed flag already set) with vehicle i's next timestamp."""
        assert self.key is not None
        ts = int(self.sign_ts[i])
        self.sign_ts[i] = ts + 1
        return sign_frame(frame, self.key, int(self.link_id[i]), ts)

    def sign_rows(self, rows: list[int], frames: list[bytes]) -> list[bytes]:
        """Sign frames[k] as vehicle rows[k] (distinct rows): one timestamp step each."""
        key = self.key
        assert key is not None
        ts = self.sign_ts[rows]
        self.sign_ts[rows] = ts + 1
        links = self.link_id[rows].tolist()
        return [
            sign_frame(f, key, link, t)
            for f, link, t in zip(frames, links, ts.tolist(), strict=True)
        ]

    def pack(self, i: int, codec: Any, msg: Any) -> bytes:
        """pymavlink-pack one message on vehicle i's codec with its sequence and timestamp."""
        codec.seq = self.next_seq(i)
        if self.key is not None:
            codec.signing.timestamp = int(self.sign_ts[i])
            data = msg.pack(codec)
            self.sign_ts[i] = codec.signing.timestamp
            return data
        return msg.pack(codec)


class VehicleLink:
    """One vehicle's handle on its kind's counters, with the pymavlink codec for single sends."""

    def __init__(self, state: KindLinkState, i: int) -> None:
        self.state = state
        self.i = i
        self.sysid = int(state.sysid[i])
        self.key = state.key
        self.tx = new_codec(self.sysid, AUTOPILOT_COMPONENT)
        if state.key is not None:
            enable_signing(self.tx, state.key, link_id=int(state.link_id[i]))

    @property
    def signed(self) -> bool:
        """True when frames must be signed."""
        return self.key is not None

    def next_seq(self, n: int = 1) -> int:
        """Reserve n sequence numbers; the first (one byte)."""
        return self.state.next_seq(self.i, n)

    def sign(self, frame: bytes) -> bytes:
        """Sign one vectorized-packed frame."""
        return self.state.sign(self.i, frame)

    def pack(self, msg: Any) -> bytes:
        """pymavlink-pack one message as this vehicle."""
        return self.state.pack(self.i, self.tx, msg)


class Outbox(Protocol):
    """How the protocol handlers answer: implemented by the endpoint (tests use a fake)."""

    @property
    def gcs_addr(self) -> Address:
        """The control center's address (PARAM_SET echoes go there too)."""
        ...

    def pack(self, msg: Any) -> bytes:
        """Frame one message as this vehicle."""
        ...

    def send(self, data: bytes, addr: Address) -> None:
        """Send framed bytes to one address."""
        ...

    def text(
        self, message: str, severity: int = mavlink.MAV_SEVERITY_INFO, addr: Address | None = None
    ) -> None:
        """A rate-limited STATUSTEXT (to `addr`, or broadcast)."""
        ...

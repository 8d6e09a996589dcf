"""MAVLink framing per remote peer on one link: a parser and a packer per sender address.

pymavlink's MAVLink object holds parse state, sequence numbers and signing state, so sharing
one across senders would interleave their byte streams; one per address is the clean shape
(docs/architecture.md, MAVLink contract). A datagram that is exactly one frame (the normal
case) is decoded in one call; anything else goes through the streaming parser. Nothing here
ever raises on bad input.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gcs.link.codec import MAVLink, MAVLinkMessage, enable_signing, new_codec, pack
from gcs.link.dialect import swarmgcs as dialect
from gcs.link.fastdecode import decode_fast
from gcs.link.transport import Address

_V2 = 0xFD
_V1 = 0xFE
_SIGNED = 0x01


@dataclass(slots=True)
class LinkCounters:
    """What arrived on a link, good and bad."""

    datagrams: int = 0
    messages: int = 0
    bad_data: int = 0
    bad_signature: int = 0
    unknown_msgid: int = 0
    oversized: int = 0


class PeerCodecs:
    """Codecs keyed by remote address; signing policy applied to each new one."""

    MAX_DATAGRAM = 4096  # largest MAVLink 2 frame is 280 bytes; anything huge is hostile

    def __init__(
        self,
        src_system: int = 255,
        src_component: int = dialect.MAV_COMP_ID_MISSIONPLANNER,
        signing_key: bytes | None = None,
        allow_unsigned: Callable[[MAVLink, int], bool] | None = None,
        max_peers: int = 4096,
    ) -> None:
        self.src_system = src_system
        self.src_component = src_component
        self.signing_key = signing_key
        self.allow_unsigned = allow_unsigned
        self.max_peers = max_peers
        self.counters = LinkCounters()
        self._codecs: dict[Address, MAVLink] = {}

    def codec(self, addr: Address) -> MAVLink:
        """The codec for a peer (created on first use)."""
        mav = self._codecs.get(addr)
        if mav is None:
            if len(self._codecs) >= self.max_peers:
                # spoofed source addresses must not grow memory without bound
                self._codecs.pop(next(iter(self._codecs)))
            mav = new_codec(self.src_system, self.src_component)
            if self.signing_key is not None:
                enable_signing(mav, self.signing_key, allow_unsigned=self.allow_unsigned)
            self._codecs[addr] = mav
        return mav

    def forget(self, addr: Address) -> None:
        """Drop a peer's parser state (e.g. after it rebooted)."""
        self._codecs.pop(addr, None)

    def decode(self, data: bytes, addr: Address) -> list[MAVLinkMessage]:
        """All valid messages in one datagram; bad frames are counted and dropped.

        Complete MAVLink 2 frames (one, or several batched in the datagram as our simulator
        and many autopilots send them) are cut out by their length byte and decoded one call
        each; anything else goes through pymavlink's streaming parser.
        """
        c = self.counters
        c.datagrams += 1
        n = len(data)
        if n > self.MAX_DATAGRAM:
            c.oversized += 1
            return []
        mav = self.codec(addr)
        out: list[MAVLinkMessage] = []
        i = 0
        while i < n:
            if data[i] != _V2 or i + 12 > n:
                break
            flags = data[i + 2]
            size = data[i + 1] + 12 + (13 if flags & _SIGNED else 0)
            if i + size > n or flags & ~_SIGNED:
                break
            frame = data if size == n else data[i : i + size]
            i += size
            try:
                msg = decode_fast(mav, frame) or mav.decode(bytearray(frame))
            except Exception as exc:  # MAVError, struct.error, anything hostile bytes cause
                self._count_bad(str(exc))
                continue
            if msg._header.msgId == dialect.MAVLINK_MSG_ID_UNKNOWN:
                c.unknown_msgid += 1
            else:
                out.append(msg)
        if i < n:
            out.extend(self._stream(mav, data[i:] if i else data))
        c.messages += len(out)
        return out

    def _stream(self, mav: MAVLink, data: bytes) -> list[MAVLinkMessage]:
        try:
            msgs = mav.parse_buffer(data) or []
        except Exception as exc:
            self._count_bad(str(exc))
            msgs = []
        # UDP datagram boundaries are frame boundaries: a truncated frame must not swallow the
        # start of the next datagram, so leftovers are dropped (and counted as bad).
        if mav.buf_len() > 0:
            self.counters.bad_data += 1
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = dialect.HEADER_LEN_V1 + 2
        out: list[MAVLinkMessage] = []
        for m in msgs:
            mid = m._header.msgId
            if mid == dialect.MAVLINK_MSG_ID_BAD_DATA:
                self._count_bad(str(getattr(m, "reason", "")))
            elif mid == dialect.MAVLINK_MSG_ID_UNKNOWN:
                self.counters.unknown_msgid += 1
            else:
                out.append(m)
        return out

    def _count_bad(self, reason: str) -> None:
        if "signature" in reason:
            self.counters.bad_signature += 1
        else:
            self.counters.bad_data += 1

    def pack(self, msg: MAVLinkMessage, addr: Address) -> bytes:
        """Encode for one peer (its own sequence numbers and signing stream)."""
        return pack(self.codec(addr), msg)

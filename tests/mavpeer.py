"""A minimal MAVLink peer for control-center tests: real frames from our codec over real UDP.

It plays a vehicle's role only as far as a test needs (heartbeats, ACKs); the full simulated
autopilot lives in vehicles_sim and has its own contract tests.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from gcs.link.codec import new_codec
from gcs.link.dialect import swarmgcs as mav


class _Proto(asyncio.DatagramProtocol):
    def __init__(self, peer: RawPeer) -> None:
        self.peer = peer

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        for m in self.peer.rx.parse_buffer(data) or []:
            if m.get_type() == "BAD_DATA":
                continue
            self.peer.received.append(m)
            self.peer.on_message(m, addr)


class RawPeer:
    """UDP endpoint with a sysid; `ack_policy(msg) -> result or None (drop)` answers commands."""

    def __init__(
        self,
        sysid: int,
        mav_type: int = mav.MAV_TYPE_GROUND_ROVER,
        ack_policy: Callable[[object], int | None] | None = None,
    ) -> None:
        self.sysid = sysid
        self.mav_type = mav_type
        self.tx = new_codec(sysid, 1)
        self.rx = new_codec(sysid, 1)
        self.ack_policy = ack_policy or (lambda m: mav.MAV_RESULT_ACCEPTED)
        self.received: list = []
        self.transport: asyncio.DatagramTransport | None = None
        self.target: tuple[str, int] | None = None
        self.time_boot_ms = 0

    async def open(self, target: tuple[str, int]) -> RawPeer:
        loop = asyncio.get_running_loop()
        self.transport, _ = await loop.create_datagram_endpoint(
            lambda: _Proto(self), local_addr=("127.0.0.1", 0)
        )
        self.target = target
        return self

    def close(self) -> None:
        if self.transport is not None:
            self.transport.close()

    def send(self, msg: object) -> None:
        assert self.transport is not None and self.target is not None
        self.transport.sendto(bytes(msg.pack(self.tx)), self.target)  # type: ignore[attr-defined]

    def heartbeat(self, custom_mode: int = 0, armed: bool = False) -> None:
        base = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            mav.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0
        )
        self.send(
            mav.MAVLink_heartbeat_message(
                self.mav_type, mav.MAV_AUTOPILOT_PX4, base, custom_mode, mav.MAV_STATE_STANDBY, 3
            )
        )

    def position(self, ned: tuple[float, float, float], vel: tuple[float, float, float]) -> None:
        self.time_boot_ms += 100
        self.send(mav.MAVLink_local_position_ned_message(self.time_boot_ms, *ned, *vel))

    def on_message(self, m: object, addr: tuple) -> None:
        if m.get_type() == "COMMAND_LONG":  # type: ignore[attr-defined]
            result = self.ack_policy(m)
            if result is not None:
                self.send(mav.MAVLink_command_ack_message(m.command, result))  # type: ignore[attr-defined]

    def of_type(self, name: str) -> list:
        return [m for m in self.received if m.get_type() == name]

"""Datagram transports behind one small interface: UDP (the product) and in-memory (tests).

A transport only moves bytes; MAVLink framing lives in `peers`. Every datagram goes to one
callback with the link id and the sender's address, which is what lets the control center key
vehicles by (link, sysid) and reply to the right address.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections.abc import Callable
from typing import Protocol

log = logging.getLogger(__name__)

Address = tuple[str, int]
DatagramHandler = Callable[[int, bytes, Address], None]


class Transport(Protocol):
    """Send bytes to an address; received datagrams go to the handler given at open time."""

    link_id: int

    def send(self, data: bytes, addr: Address) -> None: ...

    def close(self) -> None: ...

    @property
    def local_address(self) -> Address: ...


class _UdpProtocol(asyncio.DatagramProtocol):
    def __init__(self, owner: UdpTransport) -> None:
        self.owner = owner

    def datagram_received(self, data: bytes, addr: tuple) -> None:
        try:
            self.owner.handler(self.owner.link_id, data, (addr[0], addr[1]))
        except Exception:  # a bad datagram must never take the link down
            self.owner.handler_errors += 1
            log.exception("link %d: handler failed on a datagram from %s", self.owner.link_id, addr)

    def error_received(self, exc: Exception) -> None:
        # ICMP port unreachable from a vehicle that went away: expected, count it.
        self.owner.send_errors += 1


class UdpTransport:
    """One asyncio UDP socket bound to host:port (127.0.0.1 unless configured otherwise)."""

    def __init__(self, link_id: int, handler: DatagramHandler) -> None:
        self.link_id = link_id
        self.handler = handler
        self.handler_errors = 0
        self.send_errors = 0
        self.sent = 0
        self._transport: asyncio.DatagramTransport | None = None

    async def open(self, host: str, port: int) -> UdpTransport:
        """Bind; port 0 picks a free port (read it back from local_address)."""
        loop = asyncio.get_running_loop()
        transport, _ = await loop.create_datagram_endpoint(
            lambda: _UdpProtocol(self), local_addr=(host, port)
        )
        self._transport = transport  # type: ignore[assignment]
        sock = transport.get_extra_info("socket")
        if sock is not None:
            import socket

            for opt in (socket.SO_RCVBUF, socket.SO_SNDBUF):
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, opt, 4 * 1024 * 1024)
        return self

    def send(self, data: bytes, addr: Address) -> None:
        """Fire and forget; OS errors are counted, never raised."""
        if self._transport is None:
            return
        try:
            self._transport.sendto(data, addr)
            self.sent += 1
        except OSError:
            self.send_errors += 1

    def close(self) -> None:
        """Release the socket."""
        if self._transport is not None:
            self._transport.close()
            self._transport = None

    @property
    def local_address(self) -> Address:
        """(host, port) actually bound."""
        if self._transport is None:
            raise RuntimeError("transport not open")
        host, port = self._transport.get_extra_info("sockname")[:2]
        return host, port


class MemoryHub:
    """In-memory datagram network for tests: addresses are ('mem', n), delivery via the loop."""

    def __init__(self) -> None:
        self._endpoints: dict[Address, MemoryTransport] = {}
        self._next = 1

    def attach(self, link_id: int, handler: DatagramHandler) -> MemoryTransport:
        """A new endpoint with a fresh address."""
        addr = ("mem", self._next)
        self._next += 1
        ep = MemoryTransport(self, link_id, handler, addr)
        self._endpoints[addr] = ep
        return ep

    def deliver(self, data: bytes, src: Address, dst: Address) -> None:
        ep = self._endpoints.get(dst)
        if ep is not None:
            asyncio.get_running_loop().call_soon(ep.handler, ep.link_id, bytes(data), src)

    def detach(self, addr: Address) -> None:
        self._endpoints.pop(addr, None)


class MemoryTransport:
    """A Transport on a MemoryHub."""

    def __init__(self, hub: MemoryHub, link_id: int, handler: DatagramHandler, addr: Address):
        self.hub = hub
        self.link_id = link_id
        self.handler = handler
        self._addr = addr
        self.sent = 0

    def send(self, data: bytes, addr: Address) -> None:
        self.hub.deliver(data, self._addr, addr)
        self.sent += 1

    def close(self) -> None:
        self.hub.detach(self._addr)

    @property
    def local_address(self) -> Address:
        return self._addr

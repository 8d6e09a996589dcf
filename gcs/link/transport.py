"""Datagram transports behind one small interface: UDP (the product) and in-memory (tests).

A transport only moves bytes; MAVLink framing lives in `peers`. Every datagram goes to one
callback with the link id and the sender's address, which is what lets the control center key
vehicles by (link, sysid) and reply to the right address.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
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


class UdpTransport:
    """One non-blocking UDP socket bound to host:port (127.0.0.1 unless configured otherwise).

    Reads are drained in batches from one selector callback (asyncio's datagram transport does
    one recvfrom per loop iteration, which caps a Python process near 40k datagrams/s).
    """

    BATCH = 512

    def __init__(self, link_id: int, handler: DatagramHandler) -> None:
        self.link_id = link_id
        self.handler = handler
        self.handler_errors = 0
        self.send_errors = 0
        self.sent = 0
        self.received = 0
        self._sock: socket.socket | None = None
        self._loop: asyncio.AbstractEventLoop | None = None

    async def open(self, host: str, port: int) -> UdpTransport:
        """Bind; port 0 picks a free port (read it back from local_address)."""
        self._loop = asyncio.get_running_loop()
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for opt in (socket.SO_RCVBUF, socket.SO_SNDBUF):
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.SOL_SOCKET, opt, 8 * 1024 * 1024)
        # root may exceed net.core.rmem_max: a deeper queue absorbs telemetry bursts
        force = getattr(socket, "SO_RCVBUFFORCE", None)
        if force is not None:
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.SOL_SOCKET, force, 8 * 1024 * 1024)
        sock.setblocking(False)
        try:
            sock.bind((host, port))
        except OSError:
            sock.close()
            raise
        self._sock = sock
        self._loop.add_reader(sock.fileno(), self._drain)
        return self

    def _drain(self) -> None:
        sock = self._sock
        if sock is None:
            return
        handler, link = self.handler, self.link_id
        for _ in range(self.BATCH):
            try:
                data, addr = sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # ICMP port unreachable from a vehicle that went away
                self.send_errors += 1
                continue
            self.received += 1
            try:
                handler(link, data, (addr[0], addr[1]))
            except Exception:  # a bad datagram must never take the link down
                self.handler_errors += 1
                log.exception("link %d: handler failed on a datagram from %s", link, addr)

    def send(self, data: bytes, addr: Address) -> None:
        """Fire and forget; OS errors (full buffer, unreachable) are counted, never raised."""
        if self._sock is None:
            return
        try:
            self._sock.sendto(data, addr)
            self.sent += 1
        except OSError:
            self.send_errors += 1

    def close(self) -> None:
        """Release the socket."""
        if self._sock is not None:
            if self._loop is not None and not self._loop.is_closed():
                self._loop.remove_reader(self._sock.fileno())
            self._sock.close()
            self._sock = None

    @property
    def local_address(self) -> Address:
        """(host, port) actually bound."""
        if self._sock is None:
            raise RuntimeError("transport not open")
        host, port = self._sock.getsockname()[:2]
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

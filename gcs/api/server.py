"""uvicorn inside the control center's asyncio loop, as one task (no threads, no processes).

We bind the listening socket ourselves: a taken port is a clear OSError at start (uvicorn would
log and sys.exit inside a task), port 0 gives a free port we can read back, and the process's
own signal handling is left alone (uvicorn's capture_signals is disabled: Ctrl-C belongs to the
GCS, which stops the API with everything else).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
from collections.abc import Iterator

import uvicorn
from fastapi import FastAPI

from gcs.api.context import ApiContext

log = logging.getLogger(__name__)


class _EmbeddedServer(uvicorn.Server):
    """uvicorn.Server that leaves signal handling to the host process."""

    @contextlib.contextmanager
    def capture_signals(self) -> Iterator[None]:
        yield


def bind_tcp(host: str, port: int, send_buffer_bytes: int | None = None) -> socket.socket:
    """A listening, non-blocking TCP socket on (host, port); OSError names the address.

    send_buffer_bytes fixes SO_SNDBUF (inherited by accepted connections): it bounds how much a
    slow stream client can have queued in the kernel, so backpressure reaches the stream's
    coalescing buffer instead of building an autotuned multi-megabyte backlog.
    """
    infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    family, kind, proto, _, addr = infos[0]
    sock = socket.socket(family, kind, proto)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if send_buffer_bytes is not None:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, send_buffer_bytes)
        sock.bind(addr)
        sock.listen(128)
        sock.setblocking(False)
    except OSError as exc:
        sock.close()
        raise OSError(exc.errno, f"cannot listen on {host}:{port}: {exc.strerror}") from None
    return sock


class ApiServer:
    """Serves a FastAPI app on (host, port) until stop()."""

    def __init__(
        self,
        app: FastAPI,
        host: str = "127.0.0.1",
        port: int = 8080,
        ws_max_size: int = 64 * 1024,
        limit_concurrency: int = 256,
        send_buffer_bytes: int | None = 256 * 1024,
    ) -> None:
        self.app = app
        self.host = host
        self.port = port
        self.send_buffer_bytes = send_buffer_bytes
        self.config = uvicorn.Config(
            app,
            log_config=None,
            log_level="warning",
            access_log=False,
            lifespan="off",
            ws_max_size=ws_max_size,
            ws_ping_interval=10.0,
            ws_ping_timeout=10.0,
            limit_concurrency=limit_concurrency,
            h11_max_incomplete_event_size=16 * 1024,
            timeout_keep_alive=5,
            timeout_graceful_shutdown=2,
            server_header=False,
        )
        self._server: _EmbeddedServer | None = None
        self._task: asyncio.Task | None = None
        self._sock: socket.socket | None = None

    async def start(self) -> ApiServer:
        """Bind and serve; returns once uvicorn accepts connections."""
        self._sock = bind_tcp(self.host, self.port, self.send_buffer_bytes)
        self.port = self._sock.getsockname()[1]
        self._server = _EmbeddedServer(self.config)
        self._task = asyncio.get_running_loop().create_task(
            self._server.serve(sockets=[self._sock]), name="api-http"
        )
        while not self._server.started:
            if self._task.done():
                self._task.result()  # re-raise why it could not start
                raise RuntimeError("API server stopped during startup")
            await asyncio.sleep(0.01)
        log.info("API on http://%s:%d/ (OpenAPI /openapi.json)", self.url_host, self.port)
        return self

    @property
    def url_host(self) -> str:
        """Host part for URLs (IPv6 in brackets)."""
        return f"[{self.host}]" if ":" in self.host else self.host

    @property
    def url(self) -> str:
        """Base URL of the dashboard."""
        return f"http://{self.url_host}:{self.port}/"

    async def stop(self) -> None:
        """Close connections (streams get a close frame), stop the task and the stream hub."""
        ctx: ApiContext = self.app.state.ctx
        await ctx.hub.stop()
        if self._server is not None and self._task is not None:
            self._server.should_exit = True
            try:
                await asyncio.wait_for(asyncio.shield(self._task), 5.0)
            except TimeoutError:
                self._server.force_exit = True
                self._task.cancel()
                with contextlib.suppress(asyncio.CancelledError, Exception):
                    await self._task
        if self._sock is not None:
            self._sock.close()
        self._server = None
        self._task = None

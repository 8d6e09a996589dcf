"""A mission's planner in its own process, so the control center's event loop never starves.

Planning steps take tens to hundreds of milliseconds of numpy; run inline they stall ingest,
heartbeats and setpoint streams (at time_scale 10 a 120 ms step is 1.2 simulated seconds:
past PX4's 0.5 s offboard timeout), and run in a thread they fight the loop for the GIL. Here
the controller object lives in a child process: `cast` sends a call without waiting (ordered:
an observation cast before a decision is ingested before it), `call` awaits a result. The
worker is deterministic (same controller, same seed, same call order) and dies with the parent.

Calls name the controller's method itself (`planner.call(FlockingController.plan_ugvs, t, s)`),
so the arguments and the result are type-checked against the controller and a renamed method
fails loudly instead of a string going stale.
"""

from __future__ import annotations

import asyncio
import multiprocessing as mp
import queue
import signal
import threading
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any, Concatenate, Generic, ParamSpec, TypeVar, cast

_PING = "__ping__"

T = TypeVar("T")
P = ParamSpec("P")
R = TypeVar("R")


def _worker(
    conn: Connection, factory: Callable[..., Any], args: tuple[Any, ...], kwargs: dict[str, Any]
) -> None:
    # Ctrl-C reaches the whole process group: the parent decides when the planner stops
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    obj = factory(*args, **kwargs)  # the class arrives pickled by reference: imported here
    while True:
        try:
            req = conn.recv()
        except (EOFError, OSError):
            return
        if req is None:
            return
        call_id, method, a, kw = req
        try:
            result = True if method == _PING else getattr(obj, method)(*a, **kw)
            if call_id is not None:
                conn.send((call_id, True, result))
        except Exception as exc:  # report to the caller; a cast's error is sent unsolicited
            conn.send((call_id, False, f"{type(exc).__name__}: {exc}"))


class PlannerError(RuntimeError):
    """The planner raised; the message is its exception."""


class PlannerProcess(Generic[T]):
    """`factory` is an importable class; args must be picklable (pydantic configs, numpy)."""

    def __init__(self, factory: type[T], *args: Any, **kwargs: Any) -> None:
        self.factory = factory
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_worker, args=(child, factory, args, kwargs), daemon=True, name="planner"
        )
        self._proc.start()
        child.close()
        self._next = 0
        self._pending: dict[int, asyncio.Future] = {}
        self._loop: asyncio.AbstractEventLoop | None = None
        # Sends go through one thread: a busy worker stops reading, the pipe fills, and a
        # blocking send on the event loop would stall ingest and heartbeats for seconds.
        self._outbox: queue.SimpleQueue[object] = queue.SimpleQueue()
        self._sender = threading.Thread(target=self._send_forever, name="planner-send", daemon=True)
        self._sender.start()
        self.cast_errors: list[str] = []
        self.on_cast_error: Callable[[str], Any] | None = None

    def _send_forever(self) -> None:
        while True:
            item = self._outbox.get()
            try:
                self._conn.send(item)
            except (OSError, ValueError):
                return
            if item is None:
                return

    def _ensure_reader(self) -> None:
        if self._loop is None:
            self._loop = asyncio.get_running_loop()
            self._loop.add_reader(self._conn.fileno(), self._on_readable)

    def _on_readable(self) -> None:
        try:
            while self._conn.poll():
                call_id, ok, value = self._conn.recv()
                if call_id is None:
                    self.cast_errors.append(str(value))
                    if self.on_cast_error is not None:
                        self.on_cast_error(str(value))
                    continue
                fut = self._pending.pop(call_id, None)
                if fut is not None and not fut.done():
                    if ok:
                        fut.set_result(value)
                    else:
                        fut.set_exception(PlannerError(value))
        except (EOFError, OSError):
            self._fail_all("planner process ended")

    def _fail_all(self, why: str) -> None:
        if self._loop is not None:
            self._loop.remove_reader(self._conn.fileno())
        for fut in self._pending.values():
            if not fut.done():
                fut.set_exception(PlannerError(why))
        self._pending.clear()

    def _name(self, method: Callable[..., Any]) -> str:
        name = method.__name__
        if getattr(self.factory, name, None) is not method:
            raise TypeError(f"{method.__qualname__} is not a method of {self.factory.__name__}")
        return name

    def cast(
        self, method: Callable[Concatenate[T, P], Any], *args: P.args, **kwargs: P.kwargs
    ) -> None:
        """Call without waiting for the result (dropped once the planner is closed)."""
        if self._conn.closed:
            return
        self._ensure_reader()
        self._outbox.put((None, self._name(method), args, kwargs))

    async def call(
        self, method: Callable[Concatenate[T, P], R], *args: P.args, **kwargs: P.kwargs
    ) -> R:
        """Call and await the result (PlannerError if the planner raised or died)."""
        return cast(R, await self._request(self._name(method), args, kwargs))

    async def _request(self, method: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        self._ensure_reader()
        if not self._proc.is_alive():
            raise PlannerError(f"planner process exited with code {self._proc.exitcode}")
        assert self._loop is not None
        call_id = self._next
        self._next += 1
        fut = self._loop.create_future()
        self._pending[call_id] = fut
        self._outbox.put((call_id, method, args, kwargs))
        return await fut

    async def ready(self, timeout_s: float = 300.0) -> None:
        """Wait until the worker has imported everything and built the controller (which
        compiles the numba kernels: seconds from numba's cache, minutes cold on a loaded
        machine; none of it is mission time)."""
        await asyncio.wait_for(self._request(_PING, (), {}), timeout_s)

    def close(self) -> None:
        """Stop the worker (it also exits when this process dies: daemon, pipe EOF)."""
        if self._loop is not None and not self._loop.is_closed():
            self._loop.remove_reader(self._conn.fileno())
            self._loop = None
        self._outbox.put(None)
        self._sender.join(timeout=2.0)
        self._proc.join(timeout=2.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join(timeout=2.0)
        self._conn.close()
        self._fail_all("planner closed")

    @property
    def pid(self) -> int | None:
        """The worker's pid."""
        return self._proc.pid

    @property
    def alive(self) -> bool:
        """Whether the worker runs."""
        return self._proc.is_alive()

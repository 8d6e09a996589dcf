"""A service's one background loop: started once in the running event loop, stopped by
cancelling and awaiting it. Written once so every service shuts down the same way (no task
left running after stop, no second task from a second start)."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable, Coroutine
from typing import Any


class BackgroundLoop:
    """Runs `body()` as a named task between start() and stop()."""

    def __init__(self, name: str, body: Callable[[], Coroutine[Any, Any, None]]) -> None:
        self.name = name
        self._body = body
        self._task: asyncio.Task[None] | None = None

    @property
    def running(self) -> bool:
        """Whether the task exists and has not finished."""
        return self._task is not None and not self._task.done()

    def start(self) -> None:
        """Start the task (a no-op while it runs; restarts one that has ended)."""
        if not self.running:
            self._task = asyncio.get_running_loop().create_task(self._body(), name=self.name)

    async def stop(self) -> None:
        """Cancel the task and wait for it to end."""
        task, self._task = self._task, None
        if task is not None:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task

"""The control-center process as one object: link + missions + tracks (+ API and 3D view).

`swarmgcs gcs`, `swarmgcs demo` and the mavlink engine of `swarmgcs run` all build one of
these, so the same composition is what gets tested.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from gcs.config.scenario import Scenario
from gcs.link.transport import Address
from gcs.services.control_center import ControlCenter
from gcs.services.missions import MissionManager
from gcs.services.tracks import TrackRecorder

TruthSource = Callable[[], list[dict[str, Any]]]


@dataclass
class RuntimeOptions:
    """Where things listen; None disables a face."""

    listen: Address | None = None
    http: Address | None = None
    viser_port: int | None = None
    api_token: str | None = None
    token_file: str = "~/.config/swarmgcs/api.token"
    extra: dict[str, Any] = field(default_factory=dict)


class GcsRuntime:
    """Owns the control center and everything that sits on its fleet store."""

    def __init__(self, scenario: Scenario, options: RuntimeOptions | None = None) -> None:
        self.scenario = scenario
        self.options = options or RuntimeOptions()
        self.cc = ControlCenter(scenario, listen=self.options.listen)
        self.missions = MissionManager(self.cc)
        self.tracks = TrackRecorder(self.cc.store, self.cc.clock)
        self.truth: TruthSource | None = None
        self._stoppers: list[Callable[[], Any]] = []

    async def start(self) -> GcsRuntime:
        """Start the link and the recorders."""
        await self.cc.start()
        self.tracks.start()
        return self

    def add_stopper(self, stop: Callable[[], Any]) -> None:
        """Register a face's shutdown (called in reverse order at stop)."""
        self._stoppers.append(stop)

    async def stop(self) -> None:
        """Stop faces, recorders and the link."""
        for stop in reversed(self._stoppers):
            result = stop()
            if hasattr(result, "__await__"):
                await result
        self._stoppers.clear()
        await self.tracks.stop()
        await self.cc.stop()

    async def __aenter__(self) -> GcsRuntime:
        return await self.start()

    async def __aexit__(self, *exc: object) -> None:
        await self.stop()

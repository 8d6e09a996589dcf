"""Mission kind "none": hold the fleet and watch it for the scenario's duration."""

from __future__ import annotations

from typing import Any

import numpy as np

from gcs.config.scenario import Scenario
from gcs.services.control_center import ControlCenter


class HoldProgram:
    """Does not command anything; completes when the scenario's duration has elapsed."""

    kind = "none"

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        self.scenario = scenario
        self.cc = cc
        self._paused_s = 0.0

    async def run(self) -> str:
        """Wait out the duration (simulated seconds)."""
        start = self.cc.clock.now_s()
        await self.cc.clock.sleep_until(start + self.scenario.duration_s)
        return f"held the fleet for {self.scenario.duration_s:g} s"

    async def pause(self) -> None:
        """Nothing is commanded, so nothing to hold."""

    async def resume(self) -> None:
        """Nothing to resume."""

    async def abort(self) -> None:
        """Nothing to make safe."""

    def layers(self) -> dict[str, np.ndarray]:
        """No map."""
        return {}

    def detections(self) -> list[dict[str, Any]]:
        """No search."""
        return []

    def metrics(self) -> dict[str, Any]:
        """Fleet size only."""
        return {"summary": {"vehicles": len(self.cc.store.records)}, "series": {}}

    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series) for results.json."""
        return self.metrics()["summary"], {}

    def overlay(self) -> dict[str, Any]:
        """Nothing to draw."""
        return {}

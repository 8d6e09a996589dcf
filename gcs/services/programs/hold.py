"""Mission kind "none": hold the fleet and watch it for the scenario's duration."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.services.control_center import ControlCenter
from gcs.services.mission_sink import MissionSink, NullSink, RecoveryInfo
from gcs.services.programs.payloads import DetectionPayload, MetricsPayload, OverlayPayload


class HoldProgram:
    """Does not command anything; completes when the scenario's duration has elapsed.

    It watches a fleet someone else may be flying (MAVProxy, QGroundControl), so none of its
    actions sends a command: pausing or aborting it must not take vehicles from their pilot.
    """

    kind = "none"

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        self.scenario = scenario
        self.cc = cc
        self.sink: MissionSink = NullSink()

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

    def release(self, vids: Iterable[VehicleId]) -> list[VehicleId]:
        """It flies nobody, so there is nothing to let go of."""
        return []

    def commanded(self) -> list[VehicleId]:
        """Nobody."""
        return []

    def recover(self, info: RecoveryInfo) -> None:
        """Nothing to rebuild: a restarted watch waits out the duration again."""

    def layers(self) -> dict[str, Any]:
        """No map."""
        return {}

    def detections(self) -> list[DetectionPayload]:
        """No search."""
        return []

    def metrics(self) -> MetricsPayload:
        """Fleet size only."""
        return {"summary": {"vehicles": len(self.cc.store.records)}, "series": {}}

    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series) for results.json."""
        return self.metrics()["summary"], {}

    def overlay(self) -> OverlayPayload:
        """Nothing to draw."""
        return {}

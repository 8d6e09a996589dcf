"""A contract program for the mission-data routes: known layers, metrics, detections, overlay.

It implements the MissionProgram protocol exactly as gcs/api/schemas.py documents the shapes,
with analytic values (so the JSON and PNG answers can be checked cell by cell) and the awkward
cases real programs produce: numpy scalars, NaN, a detection without a position.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gcs.config.scenario import Scenario
from gcs.services.control_center import ControlCenter


def probability_grid(cells_x: int, cells_y: int) -> np.ndarray:
    """p[i, j] = (i * cells_y + j) / (n - 1): increases north, then east."""
    n = cells_x * cells_y
    return np.arange(n, dtype=float).reshape(cells_x, cells_y) / (n - 1)


class GridProgram:
    """Holds the fleet (commands nothing) and exposes analytic map data."""

    kind = "search"

    def __init__(self, scenario: Scenario, cc: ControlCenter, seed: int) -> None:
        self.scenario = scenario
        self.cc = cc
        assert scenario.world is not None
        a = scenario.world.area
        self.cells_x, self.cells_y = a.cells_x, a.cells_y
        self.paused = False
        self.t0 = cc.clock.now_s()

    async def run(self) -> str:
        await self.cc.clock.sleep(self.scenario.duration_s)
        return "duration elapsed"

    async def pause(self) -> None:
        self.paused = True

    async def resume(self) -> None:
        self.paused = False

    async def abort(self) -> None:
        self.paused = False

    def release(self, vids: object) -> list:
        return []

    def commanded(self) -> list:
        return []

    def layers(self) -> dict[str, np.ndarray]:
        p = probability_grid(self.cells_x, self.cells_y)
        certainty = np.repeat(np.linspace(0.0, 1.0, self.cells_x)[:, None], self.cells_y, axis=1)
        hormone = np.tile(np.arange(self.cells_y, dtype=float) - 2.0, (self.cells_x, 1))
        hormone[0, 0] = np.nan
        return {"probability": p, "certainty": certainty, "hormone": hormone.ravel()}

    def detections(self) -> list[dict[str, Any]]:
        return [
            {"id": "d1", "pos_ne_m": np.array([1250.0, 2750.0]), "t_s": np.float64(12.5),
             "confidence": np.float32(0.97), "vehicle": "0-1", "cell": np.int64(42)},
            {"id": "broken", "pos_ne_m": [float("nan"), 1.0]},
        ]  # fmt: skip

    def metrics(self) -> dict[str, Any]:
        t = self.cc.clock.now_s() - self.t0
        ts = np.arange(0.0, max(t, 0.0) + 1e-9, 1.0)
        return {
            "summary": {
                "coverage_fraction": {"1800": np.float64(0.25), "3600": None},
                "targets_found": np.int64(2),
                "path_length_m": float("nan"),
            },
            "series": {
                "coverage_fraction": [[float(x), float(x) / 100.0] for x in ts],
                "targets_found": [[float(x), np.int64(int(x) // 10)] for x in ts],
                "entropy": [[0.0, float("inf")], [1.0, 3.0]],
            },
        }

    def overlay(self) -> dict[str, Any]:
        return {
            "leader": {"pos_ne_m": np.array([100.0, 200.0]), "vel_ne_m_s": [1.0, 0.0]},
            "planned": {"0-1": [[0.0, 0.0], [500.0, 500.0]]},
        }


def grid_program(scenario: Scenario, cc: ControlCenter, seed: int) -> GridProgram:
    """ProgramFactory for MissionManager."""
    return GridProgram(scenario, cc, seed)

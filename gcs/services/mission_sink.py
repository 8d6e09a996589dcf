"""Where a running mission program reports what must survive a control-center crash.

Programs call the sink as facts happen; the recorder's sink writes them to the mission
database at once. After a crash the manager hands the program a RecoveryInfo rebuilt from
those rows, so it resumes on the same mission clock with the same history.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


class MissionSink(Protocol):
    """Durable facts of one mission."""

    def clock(
        self, started_wall: float, paused_total_s: float, paused_at_wall: float | None
    ) -> None:
        """The mission clock's anchor (Unix time of mission t = 0) and its pauses."""

    def metric(self, t_s: float, sample: dict[str, Any]) -> None:
        """One metrics sample."""

    def detection(self, t_s: float, detection: dict[str, Any]) -> None:
        """A detection declared by the search map."""

    def observation(
        self,
        vehicle: int,
        t_s: float,
        pos_ne_m: tuple[float, float],
        cells: np.ndarray,
        detected: np.ndarray,
    ) -> None:
        """A search observation as ingested."""


class NullSink:
    """No persistence (tests, headless runs without a database)."""

    def clock(
        self, started_wall: float, paused_total_s: float, paused_at_wall: float | None
    ) -> None:
        """Nothing kept."""

    def metric(self, t_s: float, sample: dict[str, Any]) -> None:
        """Nothing kept."""

    def detection(self, t_s: float, detection: dict[str, Any]) -> None:
        """Nothing kept."""

    def observation(
        self,
        vehicle: int,
        t_s: float,
        pos_ne_m: tuple[float, float],
        cells: np.ndarray,
        detected: np.ndarray,
    ) -> None:
        """Nothing kept."""


@dataclass
class RecoveryInfo:
    """What a restarted control center knows of a mission that was active when it died."""

    started_wall: float
    time_scale: float
    paused_total_s: float = 0.0
    paused_at_wall: float | None = None
    metrics: list[dict[str, Any]] = field(default_factory=list)
    observations: list[tuple[int, float, tuple[float, float], np.ndarray, np.ndarray]] = field(
        default_factory=list
    )
    detections: list[dict[str, Any]] = field(default_factory=list)

    def elapsed_s(self, now_wall: float | None = None) -> float:
        """Mission seconds elapsed by now (the fleet kept flying while we were down)."""
        now = time.time() if now_wall is None else now_wall
        end = self.paused_at_wall if self.paused_at_wall is not None else now
        return max(0.0, (end - self.started_wall) * self.time_scale - self.paused_total_s)

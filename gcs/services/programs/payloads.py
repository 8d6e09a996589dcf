"""The contract between a mission program and the faces (REST API, stream, dashboard, 3D view).

Programs return plain data (numbers may still be numpy scalars or NaN: the API's serializer
makes them JSON); these types say which keys exist so the API schemas (gcs/api/schemas.py),
the dashboard and the programs cannot drift apart silently.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, Protocol, TypedDict

from gcs.domain.ids import VehicleId
from gcs.services.mission_sink import MissionSink, RecoveryInfo


class MetricsPayload(TypedDict):
    """Summary numbers so far and time series as [[t_s, value], ...] per metric."""

    summary: dict[str, Any]
    series: dict[str, list[list[Any]]]


class PointState(TypedDict):
    """A point the map draws with its velocity (virtual leader, UGV group centre)."""

    pos_ne_m: list[float]
    vel_ne_m_s: list[float]


class AreaPayload(TypedDict):
    """The search area's grid."""

    cells_x: int
    cells_y: int
    cell_size_m: float


class ThreatPayload(TypedDict):
    """One threat zone of the world: kind mountain | no_fly | bad_weather."""

    id: str
    kind: str
    polygon_ne_m: list[list[float]]
    height_m: float | None


class OverlayPayload(TypedDict, total=False):
    """Extra geometry a program draws on the map; every key is optional."""

    leader: PointState
    centre: PointState
    planned: dict[str, list[list[float]]]  # vehicle id -> planned path points (north, east)
    area: AreaPayload
    threats: list[ThreatPayload]
    mission_time_s: float


class DetectionPayload(TypedDict, total=False):
    """A target the mission believes it found."""

    id: int | str
    cell: int
    pos_ne_m: list[float]
    first_s: float
    last_s: float
    probability: float
    prior_id: str | None
    declared_s: float
    vehicle_t_s: float


class MissionProgram(Protocol):
    """What the mission manager, the engines and the faces need of a program (live ones
    subclass gcs.services.programs.base.MissionProgramBase)."""

    kind: str
    sink: MissionSink

    async def run(self) -> str:
        """Fly the mission; return the completion reason (raise to fail)."""
        ...

    async def pause(self) -> None:
        """Hold the vehicles where they are (UGVs stop, UAVs loiter)."""
        ...

    async def resume(self) -> None:
        """Continue after a pause."""
        ...

    async def abort(self) -> None:
        """Stop the loops and leave the vehicles holding; must work in any state."""
        ...

    def layers(self) -> dict[str, Any]:
        """Map layers by name (search: probability, certainty, hormone)."""
        ...

    def detections(self) -> list[DetectionPayload]:
        """What the mission believes it found."""
        ...

    def metrics(self) -> MetricsPayload:
        """Summary and series so far."""
        ...

    def overlay(self) -> OverlayPayload:
        """Extra geometry for the map."""
        ...

    def release(self, vids: Iterable[VehicleId]) -> list[VehicleId]:
        """The operator takes these vehicles back; returns the ones the program had."""
        ...

    def commanded(self) -> list[VehicleId]:
        """The vehicles the program still commands."""
        ...

    def recover(self, info: RecoveryInfo) -> None:
        """Before run(): continue a mission a crashed control center was flying."""
        ...

    def results(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """(summary, series) for results.json, in the direct engine's layout."""
        ...

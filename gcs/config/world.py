"""The simulated world for section 6.3: area grid, threat zones, targets, sensors.

Visibility: `area`, `threats` and `sensor` are prior information both the vehicles and the
control center may read. `targets` is ground truth: only vehicles_sim reads it.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from gcs.config.base import StrictModel


class AreaConfig(StrictModel):
    """Lx x Ly cells of cell_size_m, north = rows (x), east = columns (y), origin at home."""

    cells_x: int = Field(100, ge=1)
    cells_y: int = Field(100, ge=1)
    cell_size_m: float = Field(500.0, gt=0.0)

    @property
    def size_ned_m(self) -> tuple[float, float]:
        """Extent north and east in metres."""
        return (self.cells_x * self.cell_size_m, self.cells_y * self.cell_size_m)


class ThreatZone(StrictModel):
    """A polygon (NED metres) with an effect: no-fly, mountain (below height) or bad weather."""

    id: str
    kind: Literal["no_fly", "mountain", "bad_weather"]
    polygon_ne_m: list[tuple[float, float]] = Field(min_length=3)
    height_m: float = Field(0.0, ge=0.0)

    @model_validator(mode="after")
    def _mountain_height(self) -> ThreatZone:
        if self.kind == "mountain" and self.height_m <= 0.0:
            raise ValueError(f"mountain {self.id!r} needs height_m > 0, got {self.height_m}")
        return self


class TargetConfig(StrictModel):
    """A ground target (6.36): static, deterministic motion, or random tours."""

    id: str
    pos_ne_m: tuple[float, float]
    motion: Literal["static", "deterministic", "random_tour"] = "static"
    speed_m_s: float = Field(0.0, ge=0.0)
    heading_deg: float = 0.0
    mean_leg_s: float = Field(600.0, gt=0.0)


class SensorConfig(StrictModel):
    """Downward sensor footprint and per-cell detection model."""

    footprint_diameter_m: float = Field(2000.0, gt=0.0)
    p_detect: float = Field(0.9, gt=0.0, le=1.0)
    p_false_alarm: float = Field(0.01, ge=0.0, lt=1.0)
    bad_weather_p_detect: float = Field(0.5, ge=0.0, le=1.0)
    rate_hz: float = Field(1.0, gt=0.0)


class WorldConfig(StrictModel):
    """Everything the search world contains."""

    area: AreaConfig = AreaConfig()
    threats: list[ThreatZone] = []
    targets: list[TargetConfig] = []
    sensor: SensorConfig = SensorConfig()

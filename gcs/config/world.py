"""The simulated world for section 6.3: area grid, threat zones, targets, sensors.

Visibility: `area`, `threats` and `sensor` are prior information both the vehicles and the
control center may read. `targets` is ground truth: only vehicles_sim reads it.

The small geometric helpers here (cell indexing, footprint discs, polygon containment) are the
one definition both sides share, so the simulated sensor and the control center's map agree on
what "cell (i, j) was inside the footprint" means. They are numpy-only and side-effect free.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field, model_validator

from gcs.config.base import StrictModel


class AreaConfig(StrictModel):
    """Lx x Ly cells of cell_size_m, north = rows (x), east = columns (y), origin at home.

    Cell (i, j) spans north [i, i+1) * cell_size_m and east [j, j+1) * cell_size_m; its flat
    index is i * cells_y + j (row-major, the SWARM_SEARCH_OBS convention).
    """

    cells_x: int = Field(100, ge=1, le=4096)
    cells_y: int = Field(100, ge=1, le=4096)
    cell_size_m: float = Field(500.0, gt=0.0)

    @property
    def size_ned_m(self) -> tuple[float, float]:
        """Extent north and east in metres."""
        return (self.cells_x * self.cell_size_m, self.cells_y * self.cell_size_m)

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return self.cells_x * self.cells_y

    def cell_of(self, pos_ne_m: ArrayLike) -> NDArray[np.int64]:
        """Flat cell index of each (north, east) point; -1 outside the area."""
        p = np.asarray(pos_ne_m, dtype=float)
        fi = np.floor(p[..., 0] / self.cell_size_m)
        fj = np.floor(p[..., 1] / self.cell_size_m)
        inside = (fi >= 0) & (fi < self.cells_x) & (fj >= 0) & (fj < self.cells_y)
        i = np.where(inside, fi, 0).astype(np.int64)
        j = np.where(inside, fj, 0).astype(np.int64)
        return np.where(inside, i * self.cells_y + j, -1)

    def cell_centers_ne_m(self, cells: ArrayLike | None = None) -> NDArray[np.float64]:
        """(n, 2) centres of the given flat cells (all cells when None)."""
        idx = np.arange(self.n_cells) if cells is None else np.asarray(cells, dtype=np.int64)
        i, j = np.divmod(idx, self.cells_y)
        return np.stack([(i + 0.5) * self.cell_size_m, (j + 0.5) * self.cell_size_m], axis=-1)

    def disc_cells(self, center_ne_m: ArrayLike, radius_m: float) -> NDArray[np.int64]:
        """Flat indices (ascending) of the cells whose centre lies within radius_m of a point.

        This is the sensor footprint: a cell counts as observed when its centre is under the
        footprint disc. Cells outside the area are dropped.
        """
        c = np.asarray(center_ne_m, dtype=float)[:2]
        if not np.all(np.isfinite(c)):
            return np.zeros(0, dtype=np.int64)
        cs = self.cell_size_m
        k = math.ceil(radius_m / cs + 0.5)
        offs = np.arange(-k, k + 1)
        i0 = math.floor(c[0] / cs)
        j0 = math.floor(c[1] / cs)
        ii = i0 + offs
        jj = j0 + offs
        dn = (ii + 0.5) * cs - c[0]
        de = (jj + 0.5) * cs - c[1]
        inside = dn[:, None] ** 2 + de[None, :] ** 2 <= radius_m * radius_m
        inside &= ((ii >= 0) & (ii < self.cells_x))[:, None]
        inside &= ((jj >= 0) & (jj < self.cells_y))[None, :]
        gi, gj = np.nonzero(inside)
        return (ii[gi] * self.cells_y + jj[gj]).astype(np.int64)


def points_in_polygon(points_ne_m: ArrayLike, polygon_ne_m: ArrayLike) -> NDArray[np.bool_]:
    """Even-odd ray casting, vectorized over points (any leading shape, last axis = 2)."""
    p = np.asarray(points_ne_m, dtype=float)
    poly = np.asarray(polygon_ne_m, dtype=float)
    x = p[..., 0][..., None]
    y = p[..., 1][..., None]
    x1, y1 = poly[:, 0], poly[:, 1]
    x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
    crosses = (y1 > y) != (y2 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    hit = crosses & (x < x_at)
    return (np.count_nonzero(hit, axis=-1) % 2) == 1


class ThreatZone(StrictModel):
    """A polygon (NED metres) with an effect: no-fly, mountain (below height) or bad weather.

    Effects (the chapter names the zones of figure 6.16 but not their effect or geometry):
    - no_fly: forbidden at any altitude.
    - mountain: forbidden below height_m (above ground, i.e. -down); flyable above it.
    - bad_weather: flyable; the sensor degrades there (SensorConfig.bad_weather_*).
    """

    id: str
    kind: Literal["no_fly", "mountain", "bad_weather"]
    polygon_ne_m: list[tuple[float, float]] = Field(min_length=3)
    height_m: float = Field(0.0, ge=0.0)

    @model_validator(mode="after")
    def _mountain_height(self) -> ThreatZone:
        if self.kind == "mountain" and self.height_m <= 0.0:
            raise ValueError(f"mountain {self.id!r} needs height_m > 0, got {self.height_m}")
        poly = np.asarray(self.polygon_ne_m, dtype=float)
        if not np.all(np.isfinite(poly)):
            raise ValueError(f"zone {self.id!r}: polygon_ne_m has non-finite vertices")
        x, y = poly[:, 0], poly[:, 1]
        area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        if area <= 0.0:
            raise ValueError(f"zone {self.id!r}: polygon_ne_m has zero area")
        return self

    def contains(self, points_ne_m: ArrayLike) -> NDArray[np.bool_]:
        """Whether each (north, east) point is inside the polygon (altitude ignored)."""
        return points_in_polygon(points_ne_m, self.polygon_ne_m)

    def forbids(self, points_ne_m: ArrayLike, altitude_m: ArrayLike) -> NDArray[np.bool_]:
        """Whether being at each point at altitude_m (above home, = -down) is a violation."""
        if self.kind == "bad_weather":
            return np.zeros(np.shape(points_ne_m)[:-1], dtype=bool)
        inside = self.contains(points_ne_m)
        if self.kind == "mountain":
            return inside & (np.asarray(altitude_m, dtype=float) < self.height_m)
        return inside

    def is_forbidden_at(self, altitude_m: float) -> bool:
        """Whether the whole polygon is closed to a vehicle flying at altitude_m."""
        if self.kind == "no_fly":
            return True
        return self.kind == "mountain" and altitude_m < self.height_m


class TargetConfig(StrictModel):
    """A ground target (6.36): static, deterministic motion, or random tours.

    deterministic: constant velocity (speed_m_s along heading_deg), reflecting at the area edge.
    random_tour: legs of exponential duration (mean mean_leg_s), each on a heading uniform on
    [0, 2 pi), at speed_m_s. heading_deg is ignored for random tours.
    """

    id: str
    pos_ne_m: tuple[float, float]
    motion: Literal["static", "deterministic", "random_tour"] = "static"
    speed_m_s: float = Field(0.0, ge=0.0)
    heading_deg: float = 0.0
    mean_leg_s: float = Field(600.0, gt=0.0)


class SensorConfig(StrictModel):
    """Downward sensor footprint and per-cell detection model.

    Each look at a cell is an independent Bernoulli trial: P(report | target) = p_detect,
    P(report | empty) = p_false_alarm; inside bad-weather zones the bad_weather_* values apply.
    """

    footprint_diameter_m: float = Field(2000.0, gt=0.0)
    p_detect: float = Field(0.9, gt=0.0, le=1.0)
    p_false_alarm: float = Field(0.01, ge=0.0, lt=1.0)
    bad_weather_p_detect: float = Field(0.5, ge=0.0, le=1.0)
    bad_weather_p_false_alarm: float | None = Field(None, ge=0.0, lt=1.0)
    rate_hz: float = Field(1.0, gt=0.0)

    @model_validator(mode="after")
    def _informative(self) -> SensorConfig:
        pf = self.p_false_alarm
        if self.p_detect <= pf:
            raise ValueError(f"p_detect ({self.p_detect}) must exceed p_false_alarm ({pf})")
        pf_bw = pf if self.bad_weather_p_false_alarm is None else self.bad_weather_p_false_alarm
        if self.bad_weather_p_detect <= pf_bw:
            raise ValueError(
                f"bad_weather_p_detect ({self.bad_weather_p_detect}) must exceed the "
                f"bad-weather false-alarm probability ({pf_bw})"
            )
        return self

    @property
    def radius_m(self) -> float:
        """Footprint radius."""
        return 0.5 * self.footprint_diameter_m

    def cell_rates(
        self, area: AreaConfig, threats: list[ThreatZone]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Per-cell (p_detect, p_false_alarm), flat row-major, with bad weather applied.

        A cell is in bad weather when its centre lies inside a bad_weather polygon.
        """
        pd = np.full(area.n_cells, self.p_detect)
        pf = np.full(area.n_cells, self.p_false_alarm)
        centers = area.cell_centers_ne_m()
        pf_bw = (
            self.p_false_alarm
            if self.bad_weather_p_false_alarm is None
            else self.bad_weather_p_false_alarm
        )
        for zone in threats:
            if zone.kind == "bad_weather":
                inside = zone.contains(centers)
                pd[inside] = self.bad_weather_p_detect
                pf[inside] = pf_bw
        return pd, pf


class RandomWorld(StrictModel):
    """Draw the targets from the scenario's seed instead of listing them (comparisons).

    prior "informative": every target has a prior blob (given to the control center) and its
    true start is drawn from it; "uniform": starts uniform over the free area and a uniform
    prior. gcs.config.randomize has the details; threats, fleet and sensor stay as written.
    """

    prior: Literal["informative", "uniform"]
    targets: int = Field(5, ge=1, le=50)
    # Misspecified informative priors (robustness; gcs.config.randomize): the blob handed to
    # the control center centred exactly prior_offset_sigma sigmas from the target's true
    # start (None: the truth is drawn from the blob), the first wrong_motion targets given the
    # wrong motion model, the last unannounced targets given no blob at all.
    prior_offset_sigma: float | None = Field(None, ge=0.0, le=20.0)
    wrong_motion: int = Field(0, ge=0, le=50)
    unannounced: int = Field(0, ge=0, le=50)

    @model_validator(mode="after")
    def _misspecified(self) -> RandomWorld:
        if self.prior == "uniform" and (
            self.prior_offset_sigma is not None or self.wrong_motion or self.unannounced
        ):
            raise ValueError(
                "prior_offset_sigma, wrong_motion and unannounced need prior = 'informative'"
            )
        for name in ("wrong_motion", "unannounced"):
            if getattr(self, name) > self.targets:
                raise ValueError(f"{name} = {getattr(self, name)} exceeds targets = {self.targets}")
        return self


class WorldConfig(StrictModel):
    """Everything the search world contains."""

    area: AreaConfig = AreaConfig()
    threats: list[ThreatZone] = []
    targets: list[TargetConfig] = []
    sensor: SensorConfig = SensorConfig()
    randomize: RandomWorld | None = None

    @model_validator(mode="after")
    def _unique_ids(self) -> WorldConfig:
        for kind, ids in (
            ("threats", [z.id for z in self.threats]),
            ("targets", [t.id for t in self.targets]),
        ):
            dup = sorted({i for i in ids if ids.count(i) > 1})
            if dup:
                raise ValueError(f"{kind}: duplicate id(s) {dup}")
        return self

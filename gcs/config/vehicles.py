"""Fleet definition: how many UGVs and UAVs, their limits, airframes and initial states.

Defaults are the paper's values (section 6.2.4); every physical quantity carries its unit.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from gcs.config.base import StrictModel

G_M_S2 = 9.8  # the chapter's g
# Random sequential placement jams near 55 % of the densest packing; asking for more than
# this fraction of the strict bound would take unbounded attempts, so it is refused at once.
RANDOM_SPAWN_FILL = 0.45


def random_spawn_capacity(radius_m: float, min_separation_m: float) -> int | None:
    """How many vehicles a random spawn may place in its disc (None: no separation asked).

    Points at least s apart in a disc of radius R have disjoint s/2 discs inside radius
    R + s/2, so at most (1 + 2R/s)^2 fit; random placement is allowed RANDOM_SPAWN_FILL of it.
    """
    if min_separation_m <= 0.0:
        return None
    bound = (1.0 + 2.0 * radius_m / min_separation_m) ** 2
    return max(1, int(RANDOM_SPAWN_FILL * bound))


class ExplicitState(StrictModel):
    """One vehicle's initial state in local NED about home (down < 0 is above ground)."""

    pos_ned_m: tuple[float, float, float]
    speed_m_s: float = Field(0.0, ge=0.0)
    heading_deg: float = 0.0
    flight_path_deg: float = 0.0


class ExplicitSpawn(StrictModel):
    """Initial states listed one by one (one per vehicle, in sysid order)."""

    kind: Literal["explicit"] = "explicit"
    states: list[ExplicitState]


class RandomSpawn(StrictModel):
    """Positions uniform in a disc, headings uniform, speeds uniform in [speed_min, speed_max].

    Every pair starts at least `min_separation_m` apart. With `braking_accel_m_s2` set the
    start is also *feasible*: every pair stays at least `min_separation_m` apart while every
    vehicle brakes to a stop along its heading at that deceleration (at most the fleet's
    accel_max), so at least one collision-free evolution exists from the start, whatever the
    controller does next; a pair closing at v needs about min_separation + v^2 / (4 a).
    """

    kind: Literal["random"] = "random"
    center_ned_m: tuple[float, float] = (0.0, 0.0)
    radius_m: float = Field(50.0, gt=0.0)
    min_separation_m: float = Field(0.0, ge=0.0)
    braking_accel_m_s2: float | None = Field(None, gt=0.0)
    speed_min_m_s: float = Field(0.0, ge=0.0)
    speed_max_m_s: float = Field(0.0, ge=0.0)
    altitude_m: float = 0.0
    seed: int = 0


class GridSpawn(StrictModel):
    """A square-ish grid; speeds and heading common to all (used for scale tests)."""

    kind: Literal["grid"] = "grid"
    center_ned_m: tuple[float, float] = (0.0, 0.0)
    spacing_m: float = Field(10.0, gt=0.0)
    speed_m_s: float = Field(0.0, ge=0.0)
    heading_deg: float = 0.0
    altitude_m: float = 0.0


Spawn = Annotated[ExplicitSpawn | RandomSpawn | GridSpawn, Field(discriminator="kind")]


def _check_spawn(spawn: ExplicitSpawn | RandomSpawn | GridSpawn, count: int) -> None:
    """Explicit states match the count; a random disc can hold the count."""
    if isinstance(spawn, ExplicitSpawn) and len(spawn.states) != count:
        raise ValueError(f"spawn.states has {len(spawn.states)} entries but count is {count}")
    if isinstance(spawn, RandomSpawn):
        cap = random_spawn_capacity(spawn.radius_m, spawn.min_separation_m)
        if cap is not None and count > cap:
            raise ValueError(
                f"count = {count} vehicles do not fit spawn.radius_m = {spawn.radius_m} with "
                f"spawn.min_separation_m = {spawn.min_separation_m}: random placement holds at "
                f"most {cap}"
            )


class UgvFleetConfig(StrictModel):
    """Ground rovers: double integrator (6.1) with acceleration and speed bounds (6.6)."""

    count: int = Field(0, ge=0, le=5000)
    sysid_base: int = Field(101, ge=1, le=255)
    accel_max_m_s2: float = Field(10.0, gt=0.0)
    speed_max_m_s: float = Field(40.0, gt=0.0)
    spawn: Spawn = RandomSpawn()

    @model_validator(mode="after")
    def _spawn_fits(self) -> UgvFleetConfig:
        _check_spawn(self.spawn, self.count)
        braking = getattr(self.spawn, "braking_accel_m_s2", None)
        if braking is not None and braking > self.accel_max_m_s2:
            raise ValueError(
                f"spawn.braking_accel_m_s2 = {braking} exceeds accel_max_m_s2 = "
                f"{self.accel_max_m_s2}: the rovers cannot brake that hard"
            )
        return self


class UavAirframe(StrictModel):
    """3-DOF point mass (6.2) with drag (6.27) and the autopilot gains of (6.23).

    Defaults: section 6.2.4. The chapter gives W and T_max in kilograms-force; we carry the
    mass in kg and compute W = m g in newtons (README errata).
    """

    mass_kg: float = Field(14400.0, gt=0.0)
    thrust_max_n: float = Field(15000.0 * G_M_S2, gt=0.0)
    wing_area_m2: float = Field(30.0, gt=0.0)
    cd0: float = Field(0.02, ge=0.0)
    k_induced: float = Field(0.1, ge=0.0)
    air_density_kg_m3: float = Field(1.25, gt=0.0)
    load_factor_max: float = Field(7.0, gt=1.0)
    bank_max_deg: float = Field(80.0, gt=0.0, lt=90.0)
    flight_path_max_deg: float = Field(20.0, gt=0.0, lt=90.0)
    v_min_m_s: float = Field(100.0, gt=0.0)
    v_max_m_s: float = Field(200.0, gt=0.0)
    omega_v_1_s: float = Field(1.0, gt=0.0)
    omega_gamma_1_s: float = Field(0.2, gt=0.0)
    omega_chi_1_s: float = Field(1.0, gt=0.0)
    chi_rate_max_rad_s: float = Field(math.pi / 9, gt=0.0)
    gamma_rate_max_rad_s: float = Field(math.pi / 9, gt=0.0)
    cruise_alt_m: float = Field(1000.0, ge=0.0)
    max_alt_m: float = Field(10000.0, gt=0.0)
    endurance_s: float | None = Field(None, gt=0.0)
    turn_radius_min_m: float | None = Field(None, gt=0.0)

    @model_validator(mode="after")
    def _speeds(self) -> UavAirframe:
        if self.v_max_m_s <= self.v_min_m_s:
            raise ValueError(
                f"v_max_m_s ({self.v_max_m_s}) must exceed v_min_m_s ({self.v_min_m_s})"
            )
        return self

    @property
    def weight_n(self) -> float:
        """W in newtons (the chapter's W)."""
        return self.mass_kg * G_M_S2


def _ordered(name: str, pair: tuple[float, float]) -> None:
    if pair[0] > pair[1]:
        raise ValueError(f"{name}: lower bound {pair[0]} exceeds upper bound {pair[1]}")


class UavRandomize(StrictModel):
    """Per-seed UAV initial states (gcs.config.randomize draws them from the scenario's seed):
    each UAV at a horizontal distance in distance_m from the centre (the UGVs' spawn centre
    unless center_ned_m is given) in a uniform direction, speed in speed_m_s, altitude in
    altitude_m, heading uniform; headings at least min_heading_separation_deg apart, UAVs at
    least min_separation_m apart horizontally and min_altitude_separation_m vertically (the
    paper scenario's UAVs are scattered on all sides with different headings and distinct
    altitudes). paper_seed keeps the scenario's own spawn: with seed 0 the paper's states."""

    distance_m: tuple[float, float] = (1000.0, 3000.0)
    speed_m_s: tuple[float, float] = (120.0, 180.0)
    altitude_m: tuple[float, float] = (1000.0, 1500.0)
    center_ned_m: tuple[float, float] | None = None
    min_heading_separation_deg: float = Field(20.0, ge=0.0, le=180.0)
    min_separation_m: float = Field(300.0, ge=0.0)
    min_altitude_separation_m: float = Field(50.0, ge=0.0)
    paper_seed: int | None = 0

    @model_validator(mode="after")
    def _ranges(self) -> UavRandomize:
        _ordered("distance_m", self.distance_m)
        _ordered("speed_m_s", self.speed_m_s)
        _ordered("altitude_m", self.altitude_m)
        if self.distance_m[0] < 0.0 or self.speed_m_s[0] <= 0.0:
            raise ValueError("distance_m must be >= 0 and speed_m_s > 0")
        return self


class UavFleetConfig(StrictModel):
    """Fixed-wing UAVs (they cannot hover: with no command they loiter)."""

    count: int = Field(0, ge=0, le=5000)
    sysid_base: int = Field(1, ge=1, le=255)
    airframe: UavAirframe = UavAirframe()
    spawn: Spawn = RandomSpawn(speed_min_m_s=100.0, speed_max_m_s=150.0, altitude_m=1000.0)
    loiter_radius_m: float = Field(400.0, gt=0.0)
    randomize: UavRandomize | None = None

    @model_validator(mode="after")
    def _spawn_fits(self) -> UavFleetConfig:
        _check_spawn(self.spawn, self.count)
        r = self.randomize
        if r is not None:
            lo, hi = r.speed_m_s
            if lo < self.airframe.v_min_m_s or hi > self.airframe.v_max_m_s:
                raise ValueError(
                    f"randomize.speed_m_s {list(r.speed_m_s)} leaves the airframe's "
                    f"[{self.airframe.v_min_m_s}, {self.airframe.v_max_m_s}] m/s"
                )
        return self

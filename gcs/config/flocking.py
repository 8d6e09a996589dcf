"""Section 6.2 mission parameters: UGV flocking by RHC, the virtual leader, UAV guidance.

Defaults are section 6.2.4's values, except where DESIGN.md section 6 records an erratum
(epsilon > 0 instead of the degenerate xi = 0).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from gcs.config.base import StrictModel


class PsoConfig(StrictModel):
    """Inertia-weight PSO (6.5 read with the section 6.2.4 parameters)."""

    particles: int = Field(20, ge=2)
    iterations: int = Field(80, ge=1)
    w_max: float = 1.2
    w_min: float = 0.1
    velocity_max: float = Field(4.0, gt=0.0)
    c1: float = Field(0.5, ge=0.0)
    c2: float = Field(0.5, ge=0.0)


class LeaderLeg(StrictModel):
    """One leg of the virtual leader's planned path: hold a turn rate for a duration."""

    duration_s: float = Field(gt=0.0)
    turn_rate_deg_s: float = 0.0
    speed_m_s: float | None = Field(None, ge=0.0)


class LeaderConfig(StrictModel):
    """The virtual leader: the control center's instruction to the flock."""

    start_ned_m: tuple[float, float] = (1020.0, 1020.0)
    speed_m_s: float = Field(25.0, ge=0.0)
    heading_deg: float = 45.0
    legs: list[LeaderLeg] = []


class UavGuidanceConfig(StrictModel):
    """Velocity-vector guidance of the UAVs over the UGV centre (6.28, 6.29)."""

    omega_circle_rad_s: float = Field(math.pi / 12, gt=0.0)
    d_avoid_m: float = Field(30.0, gt=0.0)
    sigma_a_m: float = Field(10.0, gt=0.0)
    altitude_base_m: float = Field(1000.0, ge=0.0)
    altitude_layer_m: float = Field(100.0, ge=0.0)
    rate_hz: float = Field(10.0, gt=0.0)


class FlockingConfig(StrictModel):
    """UGV flocking RHC (6.6, 6.17-6.21) and its optimizer choice."""

    optimizer: Literal["pso", "gradient", "memetic", "apf"] = "gradient"
    d_m: float = Field(15.0, gt=0.0)
    range_factor: float = Field(1.2, gt=1.0)
    epsilon: float = Field(0.1, gt=0.0)
    a: float = Field(5.0, gt=0.0)
    b: float = Field(5.0, gt=0.0)
    h: float = Field(0.9, gt=0.0, lt=1.0)
    c1: float = Field(1.0, gt=0.0)
    c2: float = Field(1.0, gt=0.0)
    horizon_s: float = Field(3.0, gt=0.0)
    period_s: float = Field(1.0, gt=0.0)
    control_horizon_s: float = Field(1.0, gt=0.0)
    safety_distance_m: float = Field(7.5, ge=0.0)
    n_tau: int = Field(3, ge=1)
    delay_compensation: bool = True
    pso: PsoConfig = PsoConfig()
    leader: LeaderConfig = LeaderConfig()
    uav: UavGuidanceConfig = UavGuidanceConfig()

    @property
    def range_m(self) -> float:
        """R_ugv, the neighbourhood radius."""
        return self.range_factor * self.d_m

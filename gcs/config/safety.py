"""`[safety]`: the separations a run is judged by (gcs/swarm/safety.py counts their losses).

UGVs: a safety radius (default half the flocking lattice spacing d, the convergence test's
own floor: 7.5 m for the paper's d = 15 m) and a contact radius (1 m: the rovers touch).
UAVs: separation is lost, as in aviation, only when a pair is closer than H_sep horizontally
AND closer than V_sep vertically (defaults 150 m and 100 m; the 100 m of section 6.2.4's
altitude layering), so UAVs stacked in altitude layers over one centre are not a loss.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from gcs.config.base import StrictModel

UGV_RADIUS_FRACTION_OF_D = 0.5
UGV_RADIUS_WITHOUT_FLOCKING_M = 7.5  # 0.5 x the paper's d = 15 m


class SafetyConfig(StrictModel):
    """Separation thresholds; `ugv_radius_m = None` derives it from the flocking lattice."""

    ugv_radius_m: float | None = Field(None, gt=0.0)
    ugv_contact_m: float = Field(1.0, gt=0.0)
    uav_horizontal_sep_m: float = Field(150.0, gt=0.0)
    uav_vertical_sep_m: float = Field(100.0, gt=0.0)

    @model_validator(mode="after")
    def _contact_inside_radius(self) -> SafetyConfig:
        if self.ugv_radius_m is not None and self.ugv_contact_m >= self.ugv_radius_m:
            raise ValueError(
                f"ugv_contact_m ({self.ugv_contact_m}) must be below ugv_radius_m "
                f"({self.ugv_radius_m})"
            )
        return self

    def ugv_radius_for(self, d_m: float | None) -> float:
        """The UGV safety radius: explicit, else 0.5 d (d the lattice spacing), else 7.5 m."""
        if self.ugv_radius_m is not None:
            return self.ugv_radius_m
        if d_m is None:
            return UGV_RADIUS_WITHOUT_FLOCKING_M
        return UGV_RADIUS_FRACTION_OF_D * d_m

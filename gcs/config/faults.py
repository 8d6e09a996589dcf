"""Fault injection scheduled in a scenario, executed by the simulator (simulated time).

- vehicle_down: the vehicle's radio and autopilot stop (it sends nothing, hears nothing); a
  rover disarms where it is, a UAV loiters (a fixed wing cannot stop). At the end of the
  window it comes back and must be taken again by the control center.
- link_blackout: only the radio stops; the vehicle's GCS-loss failsafe does the rest.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from gcs.config.base import StrictModel


class FaultEvent(StrictModel):
    """One fault on one vehicle (its index within its kind, in sysid order)."""

    kind: Literal["vehicle_down", "link_blackout"]
    vehicle_kind: Literal["uav", "ugv"]
    index: int = Field(ge=0)
    start_s: float = Field(ge=0.0)
    duration_s: float = Field(gt=0.0)

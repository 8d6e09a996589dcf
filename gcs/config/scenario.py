"""The top-level scenario: one TOML file describes fleet, world, network and mission."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from gcs.config.base import StrictModel
from gcs.config.faults import FaultEvent
from gcs.config.flocking import FlockingConfig
from gcs.config.network import LinkConfig, NetworkConfig
from gcs.config.safety import SafetyConfig
from gcs.config.search import SearchConfig
from gcs.config.vehicles import UavFleetConfig, UgvFleetConfig
from gcs.config.world import WorldConfig


class HomeConfig(StrictModel):
    """Geodetic origin of the local NED frame every vehicle and planner uses."""

    lat_deg: float = Field(47.397742, ge=-90.0, le=90.0)
    lon_deg: float = Field(8.545594, ge=-180.0, le=180.0)
    alt_m: float = 488.0


class SimConfig(StrictModel):
    """Simulation pacing: fixed physics step in simulated time, telemetry rates."""

    physics_hz: float = Field(50.0, gt=0.0, le=1000.0)
    telemetry_hz: float = Field(10.0, gt=0.0, le=200.0)
    heartbeat_hz: float = Field(1.0, gt=0.0, le=50.0)
    # PX4's COM_OF_LOSS_T: OFFBOARD without a setpoint this long (simulated s) falls to HOLD.
    # Timeouts are simulated time: at a time scale of 40 the default is 12.5 ms of wall
    # clock, less than a loaded machine's scheduling hiccups; raise it for fast runs.
    offboard_loss_s: float = Field(0.5, gt=0.0, le=60.0)


class DemoConfig(StrictModel):
    """How `swarmgcs demo` plays the scenario: fast enough that a first run shows the mission
    making progress within seconds (a two-hour search in about ten minutes)."""

    time_scale: float = Field(1.0, gt=0.0, le=1000.0)


class Scenario(StrictModel):
    """A complete, validated scenario; the single source of configuration for every process."""

    name: str
    description: str = ""
    mission: Literal["none", "flocking", "search"] = "none"
    time_scale: float = Field(1.0, gt=0.0, le=1000.0)
    duration_s: float = Field(300.0, gt=0.0)
    seed: int = 0
    home: HomeConfig = HomeConfig()
    sim: SimConfig = SimConfig()
    link: LinkConfig = LinkConfig()
    network: NetworkConfig = NetworkConfig()
    ugv: UgvFleetConfig = UgvFleetConfig()
    uav: UavFleetConfig = UavFleetConfig()
    flocking: FlockingConfig | None = None
    search: SearchConfig | None = None
    world: WorldConfig | None = None
    faults: list[FaultEvent] = []
    safety: SafetyConfig = SafetyConfig()
    demo: DemoConfig = DemoConfig()

    @model_validator(mode="after")
    def _mission_sections(self) -> Scenario:
        if self.mission == "flocking" and self.flocking is None:
            raise ValueError("mission 'flocking' needs a [flocking] section")
        if self.mission == "search" and (self.search is None or self.world is None):
            raise ValueError("mission 'search' needs [search] and [world] sections")
        d_m = self.flocking.d_m if self.flocking is not None else None
        radius = self.safety.ugv_radius_for(d_m)
        if self.safety.ugv_contact_m >= radius:
            raise ValueError(
                f"safety.ugv_contact_m ({self.safety.ugv_contact_m}) must be below the UGV "
                f"safety radius ({radius})"
            )
        if d_m is not None and radius >= d_m:
            raise ValueError(
                f"safety.ugv_radius_m ({radius}) must be below flocking.d_m ({d_m}): a "
                "healthy lattice would be a loss of separation"
            )
        for k, f in enumerate(self.faults):
            count = self.uav.count if f.vehicle_kind == "uav" else self.ugv.count
            if f.index >= count:
                raise ValueError(
                    f"faults[{k}].index = {f.index}: the scenario has {count} {f.vehicle_kind}s"
                )
        return self

    @property
    def ugv_safety_radius_m(self) -> float:
        """The UGV safety radius this scenario is judged by ([safety], else 0.5 flocking.d_m)."""
        d_m = self.flocking.d_m if self.flocking is not None else None
        return self.safety.ugv_radius_for(d_m)

    @property
    def vehicle_count(self) -> int:
        """UGVs plus UAVs."""
        return self.ugv.count + self.uav.count

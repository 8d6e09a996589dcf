"""Frozen snapshots of what the control center knows about each vehicle (from MAVLink only)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from gcs.domain.ids import VehicleId


class VehicleKind(StrEnum):
    """What HEARTBEAT.type says the vehicle is."""

    UAV = "uav"
    UGV = "ugv"
    OTHER = "other"


class LinkState(StrEnum):
    """Liveness judged from heartbeats (lost after the heartbeat timeout)."""

    CONNECTED = "connected"
    LOST = "lost"


@dataclass(frozen=True, slots=True)
class VehicleState:
    """Latest known state of one vehicle; times are vehicle time (s since its boot) unless noted.

    `received_s` / `last_heartbeat_s` are control-center simulated time at receipt.
    """

    id: VehicleId
    kind: VehicleKind
    mav_type: int
    autopilot: int
    mode: str
    custom_mode: int
    armed: bool
    system_status: int
    link_state: LinkState
    last_heartbeat_s: float
    time_boot_s: float | None = None
    pos_ned_m: tuple[float, float, float] | None = None
    vel_ned_m_s: tuple[float, float, float] | None = None
    pos_time_s: float | None = None
    pos_received_s: float | None = None
    lat_deg: float | None = None
    lon_deg: float | None = None
    alt_m: float | None = None
    heading_deg: float | None = None
    attitude_rpy_rad: tuple[float, float, float] | None = None
    battery_remaining_pct: int | None = None
    voltage_v: float | None = None
    landed_state: int | None = None
    home_lat_deg: float | None = None
    home_lon_deg: float | None = None
    home_alt_m: float | None = None
    clock_offset_s: float | None = None
    uid: int | None = None
    duplicate: bool = False
    peer: str = ""
    messages: int = 0
    lost_count: int = 0
    extra: dict[str, float] = field(default_factory=dict)

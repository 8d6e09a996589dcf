"""Wire shapes of the REST API and the WebSocket stream (pydantic; they are the OpenAPI document).

What the API expects from a mission program (gcs.services.missions.MissionProgram), so the
programs and the faces agree without importing each other:

- `layers()` -> {name: ndarray of shape (cells_x, cells_y)}: row i is north cell i, column j east
  cell j (the world.area convention: cell (i, j) spans north [i, i+1) x cell_size_m and east
  [j, j+1) x cell_size_m, origin at home). Names used by the dashboard: probability, certainty,
  hormone. The area geometry comes from the mission's scenario (`world.area`), else from
  `overlay()['area']`.
- `metrics()` -> {'summary': {key: number | null | {key: number | null}},
  'series': {name: [[t_s, value], ...]}}. Series the dashboard plots when present (first name
  found of each): search — coverage_fraction, targets_found | detections; flocking —
  neighbor_error_mean_m | mean_neighbor_distance_error_m, velocity_mismatch_m_s.
- `detections()` -> [{'pos_ne_m': [n, e], 't_s': float, 'id'?, 'vehicle'?, 'confidence'?,
  'target_id'?, ...}] (extra keys are passed through).
- `overlay()` -> {'leader': {'pos_ne_m': [n, e], 'vel_ne_m_s': [vn, ve]},
  'centre': {'pos_ne_m': [n, e], 'vel_ne_m_s': [...]},
  'planned': {vehicle_id: [[n, e], ...]},
  'threats': [{'id', 'kind', 'polygon_ne_m': [[n, e], ...], 'height_m'}],
  'area': {'cells_x', 'cells_y', 'cell_size_m'}} — every key optional.
- the runtime's `truth()` (simulation only) -> [{'id', 'pos_ne_m': [n, e], ...}].

Numbers that are not finite (NaN, inf) are sent as null: JSON has no NaN.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints

VEHICLE_ID_PATTERN = r"^([0-9]{1,6}-)?[0-9]{1,3}$"
VehicleIdText = Annotated[
    str, StringConstraints(pattern=VEHICLE_ID_PATTERN), Field(examples=["0-101", "101"])
]
CommandName = Literal["arm", "disarm", "takeoff", "land", "hold", "rtl"]
MissionAction = Literal["start", "pause", "resume", "abort"]
LayerName = Literal["probability", "certainty", "hormone"]
Vec2 = tuple[float, float]


class _Out(BaseModel):
    """Response models: closed shapes, documented in the OpenAPI."""

    model_config = ConfigDict(extra="forbid")


class _Open(BaseModel):
    """Program-produced shapes: the documented keys plus whatever else the program adds."""

    model_config = ConfigDict(extra="allow")


class _In(BaseModel):
    """Request bodies: a typo is a 422 naming the field, never silently ignored; strict
    types (false is not 0.0, "3" is not 3)."""

    model_config = ConfigDict(extra="forbid", strict=True)


# -- health ------------------------------------------------------------------------------------
class Health(_Out):
    """Liveness of the control center and what faces it offers."""

    status: Literal["ok"]
    version: str
    scenario: str
    time_s: float = Field(description="control-center simulated time")
    time_scale: float
    vehicles: int
    connected: int
    links: list[str] = Field(description="bound MAVLink UDP addresses, HOST:PORT")
    active_mission: str | None
    truth_available: bool = Field(description="a simulated ground-truth source is attached")
    viser_port: int | None = Field(description="port of the 3D view (same host), if running")


# -- vehicles ----------------------------------------------------------------------------------
class VehicleOut(_Out):
    """One vehicle as the control center knows it (MAVLink only; NED metres about home)."""

    id: str = Field(description="'LINK-SYSID'")
    link: int
    sysid: int
    kind: Literal["uav", "ugv", "other"]
    mav_type: int
    autopilot: int
    mode: str
    armed: bool
    system_status: int
    link_state: Literal["connected", "lost"]
    last_heartbeat_s: float = Field(description="control-center time of the last heartbeat")
    last_seen_age_s: float = Field(description="seconds since the last heartbeat")
    pos_ned_m: tuple[float | None, float | None, float | None] | None
    vel_ned_m_s: tuple[float | None, float | None, float | None] | None
    speed_m_s: float | None
    heading_deg: float | None = Field(description="GPS heading, else yaw, else velocity course")
    lat_deg: float | None
    lon_deg: float | None
    alt_m: float | None
    battery_remaining_pct: int | None
    voltage_v: float | None
    landed_state: int | None
    duplicate: bool
    messages: int
    lost_count: int


class VehicleList(_Out):
    """All vehicles, sorted by (link, sysid)."""

    time_s: float
    vehicles: list[VehicleOut]


class CommandRequest(_In):
    """One command for one vehicle."""

    command: CommandName
    force: bool = Field(False, description="arm/disarm: bypass pre-arm / in-air checks")
    alt_amsl_m: float | None = Field(
        None, description="takeoff: altitude AMSL; omitted = the vehicle's default"
    )


class FleetCommandRequest(CommandRequest):
    """One command for many vehicles at once."""

    vehicles: list[VehicleIdText] | None = Field(
        None,
        max_length=1000,
        description="vehicle ids ('LINK-SYSID'); omitted = every connected vehicle (of `kind`)",
    )
    kind: Literal["uav", "ugv"] | None = Field(None, description="only vehicles of this kind")


class CommandResultOut(_Out):
    """One vehicle's answer: the COMMAND_ACK result, or TIMEOUT / NOT_CONNECTED."""

    vehicle: str
    command: str
    result: str
    result_code: int | None
    ok: bool
    attempts: int
    latency_s: float | None


class CommandResponse(_Out):
    """Every addressed vehicle's result, in request order."""

    results: list[CommandResultOut]
    accepted: int
    rejected: int


# -- missions ----------------------------------------------------------------------------------
class MissionCreate(_In):
    """A mission from a shipped scenario name or an inline scenario body (same schema as TOML)."""

    scenario: str | dict[str, Any] = Field(
        description="a name in config/scenarios/ (e.g. 'search') or a full scenario object"
    )
    overrides: list[str] = Field(
        default_factory=list,
        max_length=64,
        description="dotted.key=value overrides, as `--set` on the command line",
    )
    seed: int | None = Field(None, ge=0, le=2**31 - 1)


class ScenarioInfo(_Out):
    """A shipped scenario."""

    name: str
    mission: Literal["none", "flocking", "search"] | None
    description: str
    error: str | None = Field(description="why the file does not load, if it does not")


class ScenarioList(_Out):
    """Scenarios in config/scenarios/."""

    scenarios: list[ScenarioInfo]


class TransitionOut(_Out):
    """One recorded state change."""

    t_s: float
    action: str
    from_state: str
    to_state: str
    reason: str


class MissionOut(_Out):
    """A mission's record."""

    id: str
    scenario: str
    kind: str
    state: Literal["created", "running", "paused", "completed", "aborted", "failed"]
    seed: int
    created_s: float
    started_s: float | None
    ended_s: float | None
    reason: str
    allowed_actions: list[MissionAction]
    layers: list[str] = Field(description="map layers the program offers now")
    history: list[TransitionOut]


class MissionList(_Out):
    """Missions in creation order."""

    missions: list[MissionOut]
    active: str | None


class MapLayerOut(_Out):
    """A map layer: values[i][j] is north cell i, east cell j (cell (i, j) spans
    north [i, i+1) x cell_size_m, east [j, j+1) x cell_size_m about home)."""

    mission_id: str
    layer: str
    cells_x: int
    cells_y: int
    cell_size_m: float
    min: float | None
    max: float | None
    values: list[list[float | None]]


class TrackOut(_Out):
    """One vehicle's sampled positions: [t_s, north_m, east_m, down_m]."""

    vehicle: str
    kind: str
    points: list[tuple[float, float, float, float]]


class TracksOut(_Out):
    """Every vehicle's track over the mission (or since `since_s`)."""

    mission_id: str
    since_s: float
    until_s: float | None
    tracks: list[TrackOut]


class Detection(_Open):
    """What the mission believes it found (program-defined extra keys pass through)."""

    pos_ne_m: Vec2
    t_s: float | None = None
    id: str | None = None
    vehicle: str | None = None
    confidence: float | None = None
    target_id: str | None = None


class DetectionsOut(_Out):
    """A mission's detections."""

    mission_id: str
    detections: list[Detection]


class MetricsOut(_Out):
    """A mission's metrics: summary numbers and [t_s, value] series (trimmed by since_s)."""

    mission_id: str
    summary: dict[str, Any]
    series: dict[str, list[tuple[float, float | None]]]


class OverlayOut(_Open):
    """Extra map geometry for the dashboard (see the module docstring for the keys)."""

    mission_id: str
    threats: list[dict[str, Any]] = []


class TruthTarget(_Open):
    """A simulated target's true position (only when the runtime has a truth source)."""

    pos_ne_m: Vec2
    id: str | None = None


class TruthOut(_Out):
    """Simulated ground truth (never used by the planners; shown only when asked)."""

    time_s: float
    targets: list[TruthTarget]


class ErrorOut(_Out):
    """An error: `detail` says what and, for 422, which field (FastAPI's shape)."""

    detail: str | list[dict[str, Any]]


# -- safety ------------------------------------------------------------------------------------
class SafetyAlert(_Out):
    """A pair of vehicles inside a separation threshold now (from telemetry)."""

    kind: Literal["ugv_radius", "ugv_contact", "uav_loss"]
    vehicles: tuple[str, str]
    distance_m: float
    since_s: float = Field(description="control-center time the pair went inside")
    text: str


class SafetyOut(_Out):
    """The live closest-approach monitor: thresholds, pairs inside now, the record since the
    active mission started (or since the control center started)."""

    alerts: list[SafetyAlert]
    summary: dict[str, Any] = Field(
        description="telemetry_safety_* keys (gcs/swarm/safety.py's record; null: not seen)"
    )

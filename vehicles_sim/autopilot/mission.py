"""Mission items as the mission protocol carries them, and what each one asks the vehicle to do.

Global frames only (the MAVLink mission way): 0/5 AMSL, 3/6 relative to home, 10/11 terrain
(flat ground here, so relative); 2 (MAV_FRAME_MISSION) for DO_ commands. Latitude/longitude 0/0
on a NAV item means "here" (MAVLink convention).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink

NAV_WAYPOINT = mavlink.MAV_CMD_NAV_WAYPOINT
NAV_LOITER_UNLIM = mavlink.MAV_CMD_NAV_LOITER_UNLIM
NAV_LOITER_TURNS = mavlink.MAV_CMD_NAV_LOITER_TURNS
NAV_LOITER_TIME = mavlink.MAV_CMD_NAV_LOITER_TIME
NAV_RETURN_TO_LAUNCH = mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH
NAV_LAND = mavlink.MAV_CMD_NAV_LAND
NAV_TAKEOFF = mavlink.MAV_CMD_NAV_TAKEOFF
DO_CHANGE_SPEED = mavlink.MAV_CMD_DO_CHANGE_SPEED

SUPPORTED_COMMANDS = frozenset(
    {
        NAV_WAYPOINT,
        NAV_LOITER_UNLIM,
        NAV_LOITER_TURNS,
        NAV_LOITER_TIME,
        NAV_RETURN_TO_LAUNCH,
        NAV_LAND,
        NAV_TAKEOFF,
        DO_CHANGE_SPEED,
    }
)
AMSL_FRAMES = frozenset({mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT})
RELATIVE_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    }
)
MISSION_FRAME = mavlink.MAV_FRAME_MISSION

# MISSION_STATE (newer common.xml than pymavlink 2.4.50 ships)
MISSION_STATE_NO_MISSION = 1
MISSION_STATE_NOT_STARTED = 2
MISSION_STATE_ACTIVE = 3
MISSION_STATE_COMPLETE = 5


@dataclass(frozen=True, slots=True)
class MissionItem:
    """One MISSION_ITEM_INT (x, y are lat/lon * 1e7)."""

    seq: int
    frame: int
    command: int
    current: int
    autocontinue: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: int
    y: int
    z: float
    mission_type: int = 0

    @property
    def is_nav(self) -> bool:
        """NAV commands move the vehicle; DO commands act immediately."""
        return self.command != DO_CHANGE_SPEED


def check_item(item: MissionItem) -> int:
    """MAV_MISSION_RESULT for an uploaded item (ACCEPTED when we can fly it)."""
    if item.command not in SUPPORTED_COMMANDS:
        return mavlink.MAV_MISSION_UNSUPPORTED
    values = (item.param1, item.param2, item.param3, item.param4, item.z)
    if item.command == DO_CHANGE_SPEED:
        if not math.isfinite(item.param2):
            return mavlink.MAV_MISSION_INVALID_PARAM2
        return mavlink.MAV_MISSION_ACCEPTED
    if item.frame not in AMSL_FRAMES | RELATIVE_FRAMES:
        return mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    if not math.isfinite(item.z) or abs(item.z) > 1e5:
        return mavlink.MAV_MISSION_INVALID_PARAM7
    if abs(item.x) > 900_000_000 or abs(item.y) > 1_800_000_000:
        return mavlink.MAV_MISSION_INVALID_PARAM5_X
    if any(math.isinf(v) for v in values):
        return mavlink.MAV_MISSION_INVALID
    return mavlink.MAV_MISSION_ACCEPTED


def item_target(
    item: MissionItem, origin: GeoOrigin, here_ne_m: tuple[float, float]
) -> tuple[float, float, float]:
    """(north, east, altitude above home) the item refers to; lat/lon 0/0 means `here`."""
    if item.x == 0 and item.y == 0:
        north, east = here_ne_m
    else:
        north, east, _ = origin.geodetic_to_ned(item.x * 1e-7, item.y * 1e-7, origin.alt_m)
    alt_rel = item.z - origin.alt_m if item.frame in AMSL_FRAMES else item.z
    return float(north), float(east), float(alt_rel)

"""Which way a vehicle points, by one rule the dashboard, the stream and the 3D view share:
the GPS heading when the vehicle sends one, else its attitude yaw, else its velocity course."""

from __future__ import annotations

import math
from typing import Protocol

from gcs.domain.jsonable import finite

COURSE_MIN_SPEED_M_S = 0.1  # below this the velocity's direction is noise


class HasHeading(Protocol):
    """The fields of a vehicle state the rule reads (VehicleState or the store's record)."""

    @property
    def heading_deg(self) -> float | None: ...
    @property
    def attitude_rpy_rad(self) -> tuple[float, float, float] | None: ...
    @property
    def vel_ned_m_s(self) -> tuple[float, float, float] | None: ...


def heading_deg(s: HasHeading) -> float | None:
    """Degrees clockwise from north in [0, 360), or None when nothing tells."""
    h = finite(s.heading_deg)
    if h is not None:
        return h % 360.0
    if s.attitude_rpy_rad is not None:
        yaw = finite(s.attitude_rpy_rad[2])
        if yaw is not None:
            return math.degrees(yaw) % 360.0
    if s.vel_ned_m_s is not None:
        vn, ve = finite(s.vel_ned_m_s[0]), finite(s.vel_ned_m_s[1])
        if vn is not None and ve is not None and math.hypot(vn, ve) > COURSE_MIN_SPEED_M_S:
            return math.degrees(math.atan2(ve, vn)) % 360.0
    return None

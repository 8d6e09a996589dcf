"""A UAV's search plan as flown: turn-limited arcs from a start pose, then a loiter circle.

The control center sends these to the vehicles (track points as waypoints, or the setpoint
stream of `setpoint_at`), and the direct engine flies them. A plan is a pure function of time,
so both engines (and a dashboard) agree on where the UAV should be.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from gcs.domain.angles import wrap_pi
from gcs.swarm.search.geometry import arc_track

Array = NDArray[np.float64]

_CROSS_TRACK_SCALE_M = 300.0  # cross-track error at which the correction is half its maximum
_MAX_CORRECTION_RAD = math.pi / 3.0


def _arc(psi: float, dpsi: float, length: float) -> tuple[float, float]:
    """Displacement along an arc: chord length L sinc(dpsi / 2) along the mid heading."""
    half = 0.5 * dpsi
    chord = length * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
    return chord * math.cos(psi + half), chord * math.sin(psi + half)


@dataclass(frozen=True)
class TrackPlan:
    """Next p track points of one UAV, issued at issued_s from (start, heading).

    Step k is an arc of step_m turning by dpsi_rad[k] (|dpsi| <= step_m / turn_radius_m).
    After the last point the UAV loiters on the R_min circle on side loiter_side (+1 right,
    -1 left), the side the planner checked is clear.
    """

    uav_id: int
    issued_s: float
    start_ne_m: tuple[float, float]
    start_heading_rad: float
    dpsi_rad: tuple[float, ...]
    step_m: float
    speed_m_s: float
    altitude_m: float
    turn_radius_m: float
    loiter_side: float = 1.0

    @property
    def horizon(self) -> int:
        """Number of track points."""
        return len(self.dpsi_rad)

    @property
    def step_s(self) -> float:
        """Flight time per step."""
        return self.step_m / self.speed_m_s

    @property
    def points_ne_m(self) -> Array:
        """(p, 2) track points."""
        return self._track()[0]

    @property
    def headings_rad(self) -> Array:
        """(p,) heading at each track point."""
        return self._track()[1]

    def _track(self) -> tuple[Array, Array]:
        tr = arc_track(
            np.asarray(self.start_ne_m)[None],
            np.array([self.start_heading_rad]),
            np.asarray(self.dpsi_rad)[None],
            self.step_m,
        )
        return tr.points_ne_m[0], tr.headings_rad[0]

    @cached_property
    def _step_starts(self) -> tuple[tuple[float, float, float], ...]:
        """(north, east, heading) at the start of each step and at the end of the last."""
        n, e, psi = self.start_ne_m[0], self.start_ne_m[1], self.start_heading_rad
        out = [(n, e, psi)]
        for dpsi in self.dpsi_rad:
            dn, de = _arc(psi, dpsi, self.step_m)
            n, e, psi = n + dn, e + de, psi + dpsi
            out.append((n, e, psi))
        return tuple(out)

    def pose_at(self, t_s: float) -> tuple[Array, float]:
        """Where the plan puts the UAV at time t_s: position (2,) and heading."""
        s = max(0.0, (t_s - self.issued_s) * self.speed_m_s)
        k = min(int(s // self.step_m), self.horizon)
        n, e, psi = self._step_starts[k]
        rest = s - k * self.step_m
        if k < self.horizon:
            turn = self.dpsi_rad[k] * rest / self.step_m
        else:
            turn = self.loiter_side * rest / self.turn_radius_m
        dn, de = _arc(psi, turn, rest)
        return np.array([n + dn, e + de]), psi + turn

    def setpoint_at(self, t_s: float) -> tuple[Array, Array]:
        """Reference position (2,) and velocity (2,) at t_s (feed-forward for a tracker)."""
        pos, psi = self.pose_at(t_s)
        vel = self.speed_m_s * np.array([math.cos(psi), math.sin(psi)])
        return pos, vel


def track_velocity_command(plan: TrackPlan, pos_ne_m: Array, t_s: float) -> Array:
    """Horizontal velocity command that follows the plan from the UAV's actual position.

    The plan's heading at t plus a bounded correction toward the reference point (cross-track
    and along-track error), at the plan's speed. The autopilot then limits the turn rate to
    the airframe's R_min, so the command never needs to be turn-feasible itself.
    """
    ref, psi = plan.pose_at(t_s)
    err = ref - np.asarray(pos_ne_m, dtype=float)[:2]
    cross = -math.sin(psi) * err[0] + math.cos(psi) * err[1]
    along = math.cos(psi) * err[0] + math.sin(psi) * err[1]
    chi = psi + _MAX_CORRECTION_RAD * (2.0 / math.pi) * math.atan(cross / _CROSS_TRACK_SCALE_M)
    speed = plan.speed_m_s * (1.0 + float(np.clip(along / 2000.0, -0.2, 0.2)))
    chi = float(wrap_pi(chi))
    return speed * np.array([math.cos(chi), math.sin(chi)])

"""What UAV and rover fleets share: arming, PX4 modes, failsafes, missions, events, battery.

Commands arrive one vehicle at a time (from its MAVLink endpoint) and only write array entries;
`step` then advances the whole fleet with vectorized guidance and physics. Anything the
endpoint must tell the world (mission progress, status texts, mode changes) is queued in
`events` and drained by the runner after each step.

Timeouts are in simulated time: a control center must pace heartbeats and setpoint streams by
the vehicle clock (time_boot_ms), not the wall clock, when time_scale != 1.
"""

from __future__ import annotations

import enum
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from gcs.domain import px4_modes as px4
from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.autopilot.mission import (
    MISSION_STATE_ACTIVE,
    MISSION_STATE_COMPLETE,
    MISSION_STATE_NO_MISSION,
    MISSION_STATE_NOT_STARTED,
    MissionItem,
)

HOLD = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.LOITER)
MISSION = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.MISSION)
RTL = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.RTL)
LAND = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.LAND)
TAKEOFF = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.TAKEOFF)
FOLLOW = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.FOLLOW_TARGET)
OFFBOARD = px4.encode(px4.Px4Main.OFFBOARD)

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED
DENIED = mavlink.MAV_RESULT_DENIED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED
TEMPORARILY_REJECTED = mavlink.MAV_RESULT_TEMPORARILY_REJECTED

SP_NONE, SP_VEL, SP_POS, SP_ACC = 0, 1, 2, 3
FORCE_MAGIC = 21196.0  # MAV_CMD_COMPONENT_ARM_DISARM param2: force


def each(mask: np.ndarray) -> list[int]:
    """Indices where mask is set; cheap when none is (the common case every step)."""
    return np.flatnonzero(mask).tolist() if mask.any() else []


class Capability(enum.Enum):
    """What only some vehicle kinds can do; the value completes "<kind> cannot ..."."""

    TAKEOFF = "take off"
    LAND = "land"
    FOLLOW_TARGET = "follow a target"
    ACCEL_SEQUENCE = "run acceleration sequences"


@dataclass(frozen=True, slots=True)
class Event:
    """Something vehicle `index` must report: kind in {mode, reached, current, text, armed}."""

    index: int
    kind: str
    value: Any = None
    severity: int = mavlink.MAV_SEVERITY_INFO


class FleetBase(ABC):
    """Arrays and per-vehicle logic common to both kinds; subclasses provide the physics."""

    kind = "base"
    noun = "vehicles"  # plural, for "<noun> cannot take off"
    supported_modes: frozenset[int] = frozenset()
    capabilities: frozenset[Capability] = frozenset()

    def __init__(self, n: int, origin: GeoOrigin, endurance_s: float) -> None:
        self.n = n
        self.origin = origin
        self.t_s = 0.0
        self.armed = np.zeros(n, dtype=bool)
        self.mode = np.full(n, HOLD, dtype=np.int64)
        self.home_ned_m = np.zeros((n, 3))
        self.events: list[Event] = []
        # offboard setpoints
        self.sp_kind = np.zeros(n, dtype=np.int64)
        self.sp_time_s = np.full(n, -np.inf)
        self.sp_pos_ned_m = np.zeros((n, 3))
        self.sp_vel_ned_m_s = np.zeros((n, 3))
        self.sp_acc_ned_m_s2 = np.zeros((n, 3))
        self.offboard_loss_s = np.full(n, 0.5)
        self.offboard_lost = np.zeros(n, dtype=np.int64)
        # GCS-link failsafe
        self.gcs_seen = np.zeros(n, dtype=bool)
        self.gcs_last_s = np.full(n, -np.inf)
        self.gcs_timeout_s = np.full(n, 5.0)
        self.in_failsafe = np.zeros(n, dtype=bool)
        self.failsafe_count = np.zeros(n, dtype=np.int64)
        self.resume_mode: list[int | None] = [None] * n
        # missions
        self.missions: list[list[MissionItem]] = [[] for _ in range(n)]
        self.mission_seq = np.zeros(n, dtype=np.int64)
        self.mission_done = np.zeros(n, dtype=bool)
        self.mission_started = np.zeros(n, dtype=bool)
        self.acceptance_radius_m = np.full(n, 10.0)
        self.cruise_speed_m_s = np.zeros(n)
        # battery: linear drain while armed
        self.endurance_s = np.full(n, endurance_s)
        self.armed_time_s = np.zeros(n)

    # ---- reporting -------------------------------------------------------------------------
    def emit(self, i: int, kind: str, value: Any = None, severity: int = 6) -> None:
        """Queue an event for vehicle i's endpoint."""
        self.events.append(Event(i, kind, value, severity))

    def text(self, i: int, message: str, severity: int = mavlink.MAV_SEVERITY_INFO) -> None:
        """Queue a STATUSTEXT (at most 50 characters survive the message)."""
        self.emit(i, "text", message[:50], severity)

    def battery_remaining(self) -> np.ndarray:
        """Percent left, 0..100."""
        return np.clip(100.0 * (1.0 - self.armed_time_s / self.endurance_s), 0.0, 100.0)

    def mission_state(self, i: int) -> int:
        """MISSION_STATE for MISSION_CURRENT."""
        if not self.missions[i]:
            return MISSION_STATE_NO_MISSION
        if self.mission_done[i]:
            return MISSION_STATE_COMPLETE
        return MISSION_STATE_ACTIVE if self.mission_started[i] else MISSION_STATE_NOT_STARTED

    # ---- commands (one vehicle) --------------------------------------------------------------
    def arm(self, i: int, arm: bool, force: bool = False) -> tuple[int, str]:
        """Arm or disarm; subclasses refuse disarming in flight."""
        if arm:
            if self.battery_remaining()[i] <= 0.0 and not force:
                return DENIED, "battery empty"
            if not self.armed[i]:
                self.armed[i] = True
                self.emit(i, "armed", True)
            return ACCEPTED, ""
        reason = self._disarm_refusal(i)
        if reason and not force:
            return DENIED, reason
        if self.armed[i]:
            self.armed[i] = False
            self.emit(i, "armed", False)
        return ACCEPTED, ""

    def _disarm_refusal(self, i: int) -> str:
        return ""

    def set_mode(self, i: int, custom_mode: int, by_user: bool = True) -> tuple[int, str]:
        """Switch vehicle i to a PX4 custom mode we implement."""
        if custom_mode not in self.supported_modes:
            return UNSUPPORTED, f"mode {px4.mode_name(custom_mode)} not supported"
        if by_user:
            self.resume_mode[i] = None
        result, reason = self._enter_mode(i, custom_mode)
        if result == ACCEPTED and self.mode[i] != custom_mode:
            self.mode[i] = custom_mode
        if result == ACCEPTED:
            self.emit(i, "mode", custom_mode)
        return result, reason

    @abstractmethod
    def _enter_mode(self, i: int, mode: int) -> tuple[int, str]:
        """Enter a PX4 mode as this vehicle kind can (a fixed wing cannot hover): (result, why)."""

    def set_home(self, i: int, ned_m: np.ndarray | None) -> None:
        """Home = the given point (ground level) or the vehicle's current position."""
        here = self.position_ned_m()[i] if ned_m is None else np.asarray(ned_m, dtype=float)
        self.home_ned_m[i] = (here[0], here[1], 0.0)
        self.emit(i, "home")

    def change_speed(self, i: int, speed_m_s: float) -> tuple[int, str]:
        """DO_CHANGE_SPEED: the cruise speed used by missions, hold and return."""
        if not math.isfinite(speed_m_s) or speed_m_s <= 0.0 or speed_m_s > 1000.0:
            return DENIED, f"speed {speed_m_s} out of range"
        self.cruise_speed_m_s[i] = speed_m_s
        return ACCEPTED, ""

    @abstractmethod
    def reposition(self, i: int, ne_m: tuple[float, float], alt_rel_m: float) -> tuple[int, str]:
        """DO_REPOSITION: go to a point (alt_rel_m NaN: keep the altitude) and hold there."""

    # ---- kind-specific commands: UNSUPPORTED unless the kind declares the capability -----------
    def unsupported(self, cap: Capability) -> str:
        """'' if this kind can do `cap`, else why not (checked before a command's arguments)."""
        return "" if cap in self.capabilities else f"{self.noun} cannot {cap.value}"

    def takeoff(self, i: int, alt_rel_m: float | None) -> tuple[int, str]:
        """NAV_TAKEOFF to `alt_rel_m` above home (None: the kind's default)."""
        return UNSUPPORTED, self.unsupported(Capability.TAKEOFF)

    def land(self, i: int, ne_m: tuple[float, float] | None) -> tuple[int, str]:
        """NAV_LAND at a point (None: home)."""
        return UNSUPPORTED, self.unsupported(Capability.LAND)

    def offer_centre(
        self, i: int, stamp_s: float, pos_ned: np.ndarray, vel_ned: np.ndarray
    ) -> bool:
        """A FOLLOW_TARGET report (position, velocity at `stamp_s`); False if not kept."""
        return False

    def insert_sequence(
        self, i: int, plan_id: int, t0_s: float, dt_s: float, acc_ne: np.ndarray
    ) -> bool:
        """A SWARM_ACCEL_SEQUENCE plan; False if not kept."""
        return False

    def setpoint(
        self, i: int, kind: int, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray
    ) -> None:
        """A validated offboard setpoint in local NED (kind SP_VEL, SP_POS or SP_ACC)."""
        self.sp_kind[i] = kind
        self.sp_time_s[i] = self.t_s
        self.sp_pos_ned_m[i] = pos
        self.sp_vel_ned_m_s[i] = vel
        self.sp_acc_ned_m_s2[i] = acc

    def gcs_heartbeat(self, i: int) -> None:
        """A control-station heartbeat reached vehicle i."""
        self.gcs_seen[i] = True
        self.gcs_last_s[i] = self.t_s

    # ---- missions ------------------------------------------------------------------------------
    def set_mission(self, i: int, items: list[MissionItem]) -> None:
        """Replace the mission (upload complete); execution restarts at item 0."""
        self.missions[i] = list(items)
        self.mission_seq[i] = 0
        self.mission_done[i] = False
        self.mission_started[i] = False
        if self.mode[i] == MISSION:
            self._start_item(i)
        self.emit(i, "current", 0)

    def set_mission_current(self, i: int, seq: int) -> bool:
        """Jump to item `seq` (False if out of range)."""
        if not 0 <= seq < len(self.missions[i]):
            return False
        self.mission_seq[i] = seq
        self.mission_done[i] = False
        if self.mode[i] == MISSION:
            self._start_item(i)
        self.emit(i, "current", seq)
        return True

    def _advance_mission(self, i: int) -> None:
        """The current item is done: report it, move on, run DO items at once."""
        self.emit(i, "reached", int(self.mission_seq[i]))
        self.mission_seq[i] += 1
        self._start_item(i)
        self.emit(i, "current", int(self.mission_seq[i]))

    @abstractmethod
    def _start_item(self, i: int) -> None:
        """Configure guidance for the current mission item (subclass does the flying)."""

    # ---- per-step bookkeeping (vectorized) ---------------------------------------------------
    def _failsafe_step(self) -> None:
        """GCS-link loss -> failsafe mode after the timeout; resume when heartbeats return."""
        if not self.gcs_seen.any():
            return
        silent = (self.t_s - self.gcs_last_s) > self.gcs_timeout_s
        trip = self.gcs_seen & self.armed & silent & ~self.in_failsafe
        for i in each(trip):
            self.in_failsafe[i] = True
            self.failsafe_count[i] += 1
            prev = int(self.mode[i])
            target = self._failsafe_mode(i)
            self.resume_mode[i] = prev
            self.text(i, "GCS link lost: failsafe", mavlink.MAV_SEVERITY_CRITICAL)
            if prev != target:
                self.set_mode(i, target, by_user=False)
        back = self.in_failsafe & ~silent
        for i in each(back):
            self.in_failsafe[i] = False
            resume = self.resume_mode[i]
            self.resume_mode[i] = None
            self.text(i, "GCS link regained", mavlink.MAV_SEVERITY_NOTICE)
            if resume is not None and resume != self.mode[i]:
                if resume == OFFBOARD:
                    # fresh setpoints are needed again; treat the gap as just starting now
                    self.sp_time_s[i] = self.t_s
                self.set_mode(i, resume, by_user=False)

    def _failsafe_mode(self, i: int) -> int:
        return HOLD

    def _battery_step(self, dt_s: float) -> None:
        self.armed_time_s += np.where(self.armed, dt_s, 0.0)

    @abstractmethod
    def position_ned_m(self) -> np.ndarray:
        """(N, 3) local NED positions."""

    @abstractmethod
    def velocity_ned_m_s(self) -> np.ndarray:
        """(N, 3) local NED velocities."""

    @abstractmethod
    def step(self, t_s: float, dt_s: float) -> None:
        """Advance the whole fleet to simulated time t_s (one physics step of dt_s)."""

    # ---- views the telemetry reads (vectorized over rows `idx`) -----------------------------
    @abstractmethod
    def attitude(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(roll, pitch, yaw) per vehicle, radians."""

    @abstractmethod
    def body_rates_rad_s(self, idx: np.ndarray) -> tuple[Any, Any, Any]:
        """(roll, pitch, yaw) rates of rows idx: arrays, or scalars where a kind has none."""

    @abstractmethod
    def landed_state(self) -> np.ndarray:
        """MAV_LANDED_STATE per vehicle."""

    def airspeed_m_s(self, idx: np.ndarray) -> np.ndarray:
        """VFR_HUD airspeed; without an air-data model, the ground speed."""
        vel = self.velocity_ned_m_s()[idx]
        return np.hypot(vel[:, 0], vel[:, 1])

    def throttle_pct(self, idx: np.ndarray) -> np.ndarray:
        """VFR_HUD throttle; without a thrust model, 50 % while armed."""
        return np.where(self.armed[idx], 50, 0)

    def sequence_report(self, idx: np.ndarray) -> dict[str, Any]:
        """SWARM_SEQUENCE_STATUS columns; only kinds with ACCEL_SEQUENCE stream it."""
        return {"plan_id": 0, "element": 0, "buffered": 0, "delayed_steps": 0, "starved_steps": 0}

    def truth_extras(self) -> dict[str, np.ndarray]:
        """Kind-specific ground truth beyond positions, velocities, modes (copies)."""
        return {}

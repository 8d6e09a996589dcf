"""Ground rover fleet: PX4-rover-like modes over the double integrator (6.1).

OFFBOARD is fed either by SET_POSITION_TARGET_* setpoints (velocity / position / acceleration;
lost after COM_OF_LOSS_T -> HOLD, as PX4 does) or by SWARM_ACCEL_SEQUENCE plans held in the
control-input buffer (6.2.5.2), whichever came last. Buffer-driven rovers never fail over: when
no plan covers now they brake to a stop and count "starved" steps. A disarmed rover is frozen at
its state: the scenario's initial velocities survive until the control center arms it.
Rovers cannot take off, land or follow a target (those commands are UNSUPPORTED).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gcs.domain.frames import GeoOrigin
from vehicles_sim.autopilot.accel_buffer import AccelSequenceBuffer, BufferLookup
from vehicles_sim.autopilot.guidance import (
    rover_brake_accel,
    rover_goto_accel,
    rover_velocity_accel,
)
from vehicles_sim.autopilot.mission import (
    DO_CHANGE_SPEED,
    NAV_LAND,
    NAV_LOITER_TIME,
    NAV_LOITER_TURNS,
    NAV_LOITER_UNLIM,
    NAV_RETURN_TO_LAUNCH,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    item_target,
)
from vehicles_sim.dynamics.ugv import step_ugv
from vehicles_sim.fleet.base import (
    ACCEPTED,
    DENIED,
    HOLD,
    MISSION,
    OFFBOARD,
    RTL,
    SP_ACC,
    SP_POS,
    SP_VEL,
    Capability,
    FleetBase,
    each,
)

R_STOP, R_GOTO = 0, 1


class UgvFleet(FleetBase):
    """All rovers of a simulator process: (N, 2) north/east position and velocity."""

    kind = "ugv"
    noun = "rovers"
    supported_modes = frozenset({HOLD, MISSION, RTL, OFFBOARD})
    capabilities = frozenset({Capability.ACCEL_SEQUENCE})

    def __init__(
        self,
        pos_ne_m: np.ndarray,
        vel_ne_m_s: np.ndarray,
        accel_max_m_s2: float,
        speed_max_m_s: float,
        origin: GeoOrigin,
        n_tau: int,
    ) -> None:
        n = int(np.asarray(pos_ne_m).reshape(-1, 2).shape[0])
        super().__init__(n, origin, endurance_s=7200.0)
        self.pos_ne_m = np.array(pos_ne_m, dtype=float).reshape(n, 2)
        self.vel_ne_m_s = np.array(vel_ne_m_s, dtype=float).reshape(n, 2)
        self.accel_max_m_s2 = np.full(n, float(accel_max_m_s2))
        self.speed_max_m_s = np.full(n, float(speed_max_m_s))
        self.cruise_speed_m_s[:] = 0.5 * speed_max_m_s
        self.acceptance_radius_m[:] = 2.0
        self.home_ned_m[:, :2] = self.pos_ne_m
        self.buffer = AccelSequenceBuffer(n, n_tau)
        self.guide = np.full(n, R_STOP, dtype=np.int64)
        self.tgt_ne_m = self.pos_ne_m.copy()
        self.hold_s = np.full(n, np.nan)  # mission loiter time at the current waypoint
        self.arrived_s = np.full(n, np.nan)
        self.offboard_entered_s = np.full(n, -np.inf)
        self.acc_ne_m_s2 = np.zeros((n, 2))
        speed = np.hypot(self.vel_ne_m_s[:, 0], self.vel_ne_m_s[:, 1])
        self.yaw_rad = np.where(
            speed > 0.1, np.arctan2(self.vel_ne_m_s[:, 1], self.vel_ne_m_s[:, 0]), 0.0
        )
        self.yaw_rate_rad_s = np.zeros(n)
        self.last_lookup: BufferLookup | None = None

    # ---- views -----------------------------------------------------------------------------------
    def position_ned_m(self) -> np.ndarray:
        return np.column_stack([self.pos_ne_m, np.zeros(self.n)])

    def velocity_ned_m_s(self) -> np.ndarray:
        return np.column_stack([self.vel_ne_m_s, np.zeros(self.n)])

    def attitude(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rovers stay level; yaw follows the velocity while moving."""
        zeros = np.zeros(self.n)
        return zeros, zeros, self.yaw_rad

    def body_rates_rad_s(self, idx: np.ndarray) -> tuple[float, float, np.ndarray]:
        """Level: only the yaw rate."""
        return 0.0, 0.0, self.yaw_rate_rad_s[idx]

    def landed_state(self) -> np.ndarray:
        """Always MAV_LANDED_STATE_ON_GROUND."""
        return np.ones(self.n, dtype=np.int64)

    def sequence_report(self, idx: np.ndarray) -> dict[str, Any]:
        """The control-input buffer's last lookup and step counters."""
        buf, look = self.buffer, self.last_lookup
        return {
            "plan_id": look.plan_id[idx] if look is not None else 0,
            "element": look.element[idx] if look is not None else 0,
            "buffered": buf.buffered()[idx],
            "delayed_steps": np.minimum(buf.delayed_steps[idx], 2**32 - 1),
            "starved_steps": np.minimum(buf.starved_steps[idx], 2**32 - 1),
        }

    # ---- commands --------------------------------------------------------------------------------
    def _enter_mode(self, i: int, mode: int) -> tuple[int, str]:
        self.hold_s[i] = np.nan
        if mode == HOLD:
            self.guide[i] = R_STOP
        elif mode == RTL:
            self.guide[i] = R_GOTO
            self.tgt_ne_m[i] = self.home_ned_m[i, :2]
        elif mode == MISSION:
            if not self.missions[i]:
                return DENIED, "no mission"
            self.mission_started[i] = True
            if self.mission_done[i]:
                self.mission_seq[i] = 0
                self.mission_done[i] = False
            self.mode[i] = MISSION
            self._start_item(i)
        elif mode == OFFBOARD:
            self.offboard_entered_s[i] = self.t_s
            self.guide[i] = R_STOP
        return ACCEPTED, ""

    def reposition(self, i: int, ne_m: tuple[float, float], alt_rel_m: float) -> tuple[int, str]:
        """DO_REPOSITION: drive to a point and stop there (mode HOLD)."""
        result, reason = self.set_mode(i, HOLD)
        if result == ACCEPTED:
            self.guide[i] = R_GOTO
            self.tgt_ne_m[i] = ne_m
        return result, reason

    def setpoint(
        self, i: int, kind: int, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray
    ) -> None:
        """A SET_POSITION_TARGET_* setpoint takes over from any buffered sequence."""
        super().setpoint(i, kind, pos, vel, acc)
        self.buffer.clear(i)

    def insert_sequence(
        self, i: int, plan_id: int, t0_s: float, dt_s: float, acc_ne: np.ndarray
    ) -> bool:
        """A SWARM_ACCEL_SEQUENCE plan for rover i (the newest source of setpoints wins)."""
        kept = self.buffer.insert(i, plan_id, t0_s, dt_s, acc_ne)
        if kept:
            self.sp_kind[i] = 0
        return kept

    # ---- missions --------------------------------------------------------------------------------
    def _start_item(self, i: int) -> None:
        items = self.missions[i]
        self.hold_s[i] = np.nan
        self.arrived_s[i] = np.nan
        while self.mission_seq[i] < len(items) and items[self.mission_seq[i]].command in (
            DO_CHANGE_SPEED,
            NAV_TAKEOFF,
        ):
            item = items[self.mission_seq[i]]
            if item.command == DO_CHANGE_SPEED and item.param2 > 0:
                self.change_speed(i, item.param2)
            self.emit(i, "reached", int(self.mission_seq[i]))
            self.mission_seq[i] += 1
        if self.mission_seq[i] >= len(items):
            self.mission_done[i] = True
            self.guide[i] = R_STOP
            self.text(i, "mission complete")
            return
        item = items[self.mission_seq[i]]
        here = (float(self.pos_ne_m[i, 0]), float(self.pos_ne_m[i, 1]))
        north, east, _ = item_target(item, self.origin, here)
        if item.command == NAV_RETURN_TO_LAUNCH:
            self.mission_done[i] = True
            self.set_mode(i, RTL, by_user=False)
            return
        self.guide[i] = R_GOTO
        self.tgt_ne_m[i] = (north, east)
        if item.command == NAV_LOITER_TIME:
            self.hold_s[i] = max(item.param1, 0.0)
        elif item.command in (NAV_LOITER_UNLIM, NAV_LAND):
            self.hold_s[i] = np.inf
        elif item.command in (NAV_WAYPOINT, NAV_LOITER_TURNS):
            self.hold_s[i] = max(item.param1, 0.0) if item.command == NAV_WAYPOINT else 0.0

    # ---- physics ---------------------------------------------------------------------------------
    def step(self, t_s: float, dt_s: float) -> None:
        """Advance every armed rover to simulated time t_s (one physics step of dt_s)."""
        self.t_s = t_s
        self._failsafe_step()
        off = self.mode == OFFBOARD
        seq = self.buffer.has_plans()
        last = np.maximum(self.sp_time_s, self.offboard_entered_s)
        fresh = (t_s - last) <= self.offboard_loss_s
        for i in each(off & ~seq & ~fresh):
            self.offboard_lost[i] += 1
            self.text(i, "offboard setpoints lost: hold", 4)
            self.set_mode(i, HOLD, by_user=False)
        off = self.mode == OFFBOARD
        use_seq = off & seq
        look = self.buffer.lookup(t_s, count_steps=use_seq & self.armed)
        self.last_lookup = look
        use_sp = off & ~seq & fresh

        pos, vel = self.pos_ne_m, self.vel_ne_m_s
        acc = rover_brake_accel(vel, dt_s)
        goto = (self.guide == R_GOTO) & ~off
        pos_sp = use_sp & (self.sp_kind == SP_POS)
        target = self.tgt_ne_m.copy()
        target[pos_sp] = self.sp_pos_ned_m[pos_sp, :2]
        cruise = np.minimum(self.cruise_speed_m_s, self.speed_max_m_s)
        g_acc, _ = rover_goto_accel(pos, vel, target, cruise, self.accel_max_m_s2, dt_s)
        acc = np.where((goto | pos_sp)[:, None], g_acc, acc)
        v_acc = rover_velocity_accel(vel, self.sp_vel_ned_m_s[:, :2], dt_s, 0.0)
        acc = np.where((use_sp & (self.sp_kind == SP_VEL))[:, None], v_acc, acc)
        sp_acc = self.sp_acc_ned_m_s2[:, :2]
        acc = np.where((use_sp & (self.sp_kind == SP_ACC))[:, None], sp_acc, acc)
        acc = np.where((use_seq & look.covered)[:, None], look.acc_ne_m_s2, acc)

        moving = self.armed
        new_pos, new_vel = step_ugv(pos, vel, acc, dt_s, self.accel_max_m_s2, self.speed_max_m_s)
        self.pos_ne_m = np.where(moving[:, None], new_pos, pos)
        self.vel_ne_m_s = np.where(moving[:, None], new_vel, vel)
        self.acc_ne_m_s2 = np.where(moving[:, None], (self.vel_ne_m_s - vel) / dt_s, 0.0)
        speed = np.hypot(self.vel_ne_m_s[:, 0], self.vel_ne_m_s[:, 1])
        new_yaw = np.where(
            speed > 0.1, np.arctan2(self.vel_ne_m_s[:, 1], self.vel_ne_m_s[:, 0]), self.yaw_rad
        )
        self.yaw_rate_rad_s = ((new_yaw - self.yaw_rad + np.pi) % (2 * np.pi) - np.pi) / dt_s
        self.yaw_rad = new_yaw
        self._battery_step(dt_s)

        mission = (self.mode == MISSION) & (self.guide == R_GOTO) & self.armed
        d = np.hypot(*(self.pos_ne_m - self.tgt_ne_m).T)
        arrive = mission & np.isnan(self.arrived_s) & (d < self.acceptance_radius_m)
        self.arrived_s[arrive] = t_s
        for i in each(arrive & np.isinf(self.hold_s)):
            self.mission_done[i] = True
            self.emit(i, "reached", int(self.mission_seq[i]))
            self.guide[i] = R_STOP
        done = mission & ((t_s - self.arrived_s) >= np.nan_to_num(self.hold_s, nan=0.0))
        for i in each(done & ~np.isinf(self.hold_s)):
            self._advance_mission(i)

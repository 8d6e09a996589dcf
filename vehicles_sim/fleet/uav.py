"""Fixed-wing UAV fleet: PX4-like modes over the 3-DOF model and the velocity-vector autopilot.

Guidance per vehicle is one of: on the ground, orbit (hold, return, position setpoints, mission
loiters: one vector-field law flies to and then circles a point), go-to (mission waypoints),
velocity (offboard), follow (the UGV centre, 6.2.3 case 1 / case 2), takeoff climb, landing.
A fixed wing cannot hover, so every "stop" is a circle. A UAV on the ground that is armed and
asked to fly is launched (catapult: it starts at v_min); landing touches down and disarms.
"""

from __future__ import annotations

import math

import numpy as np

from gcs.config.vehicles import UavAirframe
from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.autopilot.centre_buffer import CentreBuffer
from vehicles_sim.autopilot.guidance import climb_gamma, uav_goto, uav_orbit, uav_velocity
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
from vehicles_sim.autopilot.velocity_vector import (
    turn_rate_limit_rad_s,
    velocity_vector_control,
)
from vehicles_sim.dynamics.uav import (
    CHI,
    DOWN,
    EAST,
    GAMMA,
    NORTH,
    UavParams,
    V,
    fast_clip,
    step_uav,
)
from vehicles_sim.fleet.base import (
    ACCEPTED,
    DENIED,
    FOLLOW,
    HOLD,
    LAND,
    MISSION,
    OFFBOARD,
    RTL,
    SP_ACC,
    SP_POS,
    SP_VEL,
    TAKEOFF,
    Capability,
    FleetBase,
    each,
)

G_GROUND, G_ORBIT, G_GOTO, G_VEL, G_FOLLOW, G_TAKEOFF, G_LAND = range(7)
GLIDE_RAD = math.radians(6.0)
TAKEOFF_DONE_M = 5.0


class UavFleet(FleetBase):
    """All UAVs of a simulator process; `state` rows are [v, gamma, chi, north, east, down]."""

    kind = "uav"
    noun = "fixed-wing UAVs"
    supported_modes = frozenset({HOLD, MISSION, RTL, LAND, TAKEOFF, FOLLOW, OFFBOARD})
    capabilities = frozenset({Capability.TAKEOFF, Capability.LAND, Capability.FOLLOW_TARGET})

    def __init__(
        self,
        airframes: list[UavAirframe],
        states: np.ndarray,
        origin: GeoOrigin,
        loiter_radius_m: float,
        follow_radius_m: float,
        centre_timeout_s: float,
    ) -> None:
        n = len(airframes)
        endurance = airframes[0].endurance_s if airframes and airframes[0].endurance_s else 7200.0
        super().__init__(n, origin, endurance)
        self.params = UavParams.from_airframes(airframes)
        self.state = np.array(states, dtype=float).reshape(n, 6)
        self.on_ground = (self.state[:, V] < 1.0) & (self.state[:, DOWN] >= -0.5)
        self.state[self.on_ground, V] = 0.0
        self.state[self.on_ground, GAMMA] = 0.0
        self.state[self.on_ground, DOWN] = 0.0
        airborne = ~self.on_ground
        v_lo, v_hi = self.params.v_min_m_s, self.params.v_max_m_s
        self.state[airborne, V] = fast_clip(self.state[airborne, V], v_lo[airborne], v_hi[airborne])
        self.armed[:] = airborne  # a UAV spawned in flight is flying, hence armed
        self.home_ned_m[:, :2] = self.state[:, NORTH : EAST + 1]
        self.cruise_speed_m_s[:] = v_lo + 0.2 * (v_hi - v_lo)
        self.acceptance_radius_m[:] = 100.0
        self.loiter_radius_m = np.full(n, float(loiter_radius_m))
        self.follow_radius_m = np.full(n, float(follow_radius_m))
        self.centre_timeout_s = np.full(n, float(centre_timeout_s))
        self.takeoff_alt_m = np.full(n, 100.0)
        self.rtl_alt_m = np.full(n, 100.0)
        self.failsafe_action = np.zeros(n, dtype=np.int64)  # 0 loiter, 1 return
        self.centre = CentreBuffer(n)
        self.guide = np.where(airborne, G_ORBIT, G_GROUND).astype(np.int64)
        self.tgt_ne_m = self.state[:, NORTH : EAST + 1].copy()
        self.tgt_alt_m = -self.state[:, DOWN].copy()
        self.orbit_radius_m = self.loiter_radius_m.copy()
        self.clockwise = np.ones(n, dtype=bool)
        self.takeoff_chi = self.state[:, CHI].copy()
        self.item_duration_s = np.full(n, np.nan)  # loiter items: time to stay once there
        self.item_arrived_s = np.full(n, np.nan)
        self.offboard_entered_s = np.full(n, -np.inf)
        self.fallback_follow = np.zeros(n, dtype=bool)
        self.thrust_n = np.zeros(n)
        self.load_factor = np.ones(n)
        self.bank_rad = np.zeros(n)
        self.rates = np.zeros((n, 3))  # roll, pitch, yaw rates (rad/s)
        self.ground_strikes = np.zeros(n, dtype=np.int64)

    # ---- views -----------------------------------------------------------------------------------
    def position_ned_m(self) -> np.ndarray:
        return self.state[:, NORTH : DOWN + 1]

    def velocity_ned_m_s(self) -> np.ndarray:
        v, gam, chi = self.state[:, V], self.state[:, GAMMA], self.state[:, CHI]
        cg = np.cos(gam)
        return np.column_stack([v * cg * np.cos(chi), v * cg * np.sin(chi), -v * np.sin(gam)])

    def attitude(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(roll = bank mu, pitch = flight-path angle, yaw = heading): a point mass has no AoA."""
        return self.bank_rad, self.state[:, GAMMA], self.state[:, CHI]

    def body_rates_rad_s(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.rates[idx, 0], self.rates[idx, 1], self.rates[idx, 2]

    def landed_state(self) -> np.ndarray:
        """MAV_LANDED_STATE per UAV."""
        out = np.where(self.on_ground, 1, 2)
        out = np.where(~self.on_ground & (self.guide == G_TAKEOFF), 3, out)
        return np.where(~self.on_ground & (self.guide == G_LAND), 4, out)

    def airspeed_m_s(self, idx: np.ndarray) -> np.ndarray:
        """The model's true airspeed (no wind: the state's v)."""
        return self.state[idx, V]

    def throttle_pct(self, idx: np.ndarray) -> np.ndarray:
        """Thrust as a percentage of the airframe's maximum."""
        return np.round(100.0 * self.thrust_n[idx] / self.params.thrust_max_n[idx])

    def truth_extras(self) -> dict[str, np.ndarray]:
        """The 3-DOF state rows [v, gamma, chi, north, east, down]."""
        return {"state": self.state.copy()}

    # ---- commands --------------------------------------------------------------------------------
    def _disarm_refusal(self, i: int) -> str:
        return "" if self.on_ground[i] else "in air"

    def _failsafe_mode(self, i: int) -> int:
        return RTL if self.failsafe_action[i] == 1 else HOLD

    def _orbit_here(self, i: int, alt_m: float | None = None) -> None:
        self.guide[i] = G_ORBIT if not self.on_ground[i] else G_GROUND
        self.tgt_ne_m[i] = self.state[i, NORTH : EAST + 1]
        self.tgt_alt_m[i] = -self.state[i, DOWN] if alt_m is None else alt_m
        self.orbit_radius_m[i] = self.loiter_radius_m[i]
        self.item_duration_s[i] = np.nan

    def _enter_mode(self, i: int, mode: int) -> tuple[int, str]:
        self.item_duration_s[i] = np.nan
        if mode == HOLD:
            self._orbit_here(i)
        elif mode == TAKEOFF:
            if not self.armed[i]:
                return DENIED, "not armed"
            self.guide[i] = G_TAKEOFF
            self.tgt_alt_m[i] = self.takeoff_alt_m[i]
            self.takeoff_chi[i] = self.state[i, CHI]
        elif mode == RTL:
            if self.on_ground[i]:
                self.guide[i] = G_GROUND
            else:
                self.guide[i] = G_ORBIT
                self.tgt_ne_m[i] = self.home_ned_m[i, :2]
                self.tgt_alt_m[i] = max(-self.state[i, DOWN], self.rtl_alt_m[i])
                self.orbit_radius_m[i] = self.loiter_radius_m[i]
        elif mode == LAND:
            if self.on_ground[i]:
                self.guide[i] = G_GROUND
            else:
                if self.guide[i] != G_LAND:
                    self.tgt_ne_m[i] = self.home_ned_m[i, :2]
                self.guide[i] = G_LAND
                self.tgt_alt_m[i] = -self.state[i, DOWN]
        elif mode == MISSION:
            if not self.missions[i]:
                return DENIED, "no mission"
            self.mission_started[i] = True
            if self.mission_done[i]:
                self.mission_seq[i] = 0
                self.mission_done[i] = False
            self.mode[i] = MISSION
            self._start_item(i)
        elif mode == FOLLOW:
            self.guide[i] = G_FOLLOW
            self.tgt_ne_m[i] = self.state[i, NORTH : EAST + 1]
            alt = -self.state[i, DOWN]
            self.tgt_alt_m[i] = alt if not self.on_ground[i] else self.takeoff_alt_m[i]
        elif mode == OFFBOARD:
            self.offboard_entered_s[i] = self.t_s
            self.fallback_follow[i] = False
            self._orbit_here(i)
        return ACCEPTED, ""

    def takeoff(self, i: int, alt_rel_m: float | None) -> tuple[int, str]:
        """NAV_TAKEOFF: climb to `alt_rel_m` above home (default MIS_TAKEOFF_ALT), then hold."""
        alt = self.takeoff_alt_m[i] if alt_rel_m is None else alt_rel_m
        if not math.isfinite(alt) or alt <= 0.0 or alt > self.params.max_alt_m[i]:
            return DENIED, f"takeoff altitude {alt} out of range"
        if not self.armed[i]:
            return DENIED, "not armed"
        self.resume_mode[i] = None
        result, reason = self.set_mode(i, TAKEOFF)
        self.tgt_alt_m[i] = alt
        return result, reason

    def land(self, i: int, ne_m: tuple[float, float] | None) -> tuple[int, str]:
        """NAV_LAND at a point (default: home)."""
        self.tgt_ne_m[i] = self.home_ned_m[i, :2] if ne_m is None else ne_m
        self.guide[i] = G_LAND if not self.on_ground[i] else G_GROUND
        return self.set_mode(i, LAND)

    def reposition(self, i: int, ne_m: tuple[float, float], alt_rel_m: float) -> tuple[int, str]:
        """DO_REPOSITION: hold (circle) over a point."""
        result, reason = self.set_mode(i, HOLD)
        if result == ACCEPTED and not self.on_ground[i]:
            self.tgt_ne_m[i] = ne_m
            if math.isfinite(alt_rel_m):
                self.tgt_alt_m[i] = alt_rel_m
        return result, reason

    def offer_centre(
        self, i: int, stamp_s: float, pos_ned: np.ndarray, vel_ned: np.ndarray
    ) -> bool:
        """A FOLLOW_TARGET (UGV group centre) for UAV i."""
        return self.centre.offer(i, stamp_s, pos_ned, vel_ned)

    # ---- missions --------------------------------------------------------------------------------
    def _start_item(self, i: int) -> None:
        items = self.missions[i]
        self.item_duration_s[i] = np.nan
        self.item_arrived_s[i] = np.nan
        while self.mission_seq[i] < len(items) and items[self.mission_seq[i]].command == (
            DO_CHANGE_SPEED
        ):
            item = items[self.mission_seq[i]]
            if item.param2 > 0:
                self.change_speed(i, item.param2)
            self.emit(i, "reached", int(self.mission_seq[i]))
            self.mission_seq[i] += 1
        if self.mission_seq[i] >= len(items):
            self.mission_done[i] = True
            self._orbit_here(i)
            self.text(i, "mission complete")
            return
        item = items[self.mission_seq[i]]
        here = (float(self.state[i, NORTH]), float(self.state[i, EAST]))
        north, east, alt = item_target(item, self.origin, here)
        if item.command == NAV_TAKEOFF:
            self.guide[i] = G_TAKEOFF
            self.tgt_alt_m[i] = alt if alt > 0 else self.takeoff_alt_m[i]
            self.takeoff_chi[i] = self.state[i, CHI]
        elif item.command == NAV_WAYPOINT:
            self.guide[i] = G_GOTO
            self.tgt_ne_m[i] = (north, east)
            self.tgt_alt_m[i] = alt
        elif item.command in (NAV_LOITER_UNLIM, NAV_LOITER_TIME, NAV_LOITER_TURNS):
            self.guide[i] = G_ORBIT
            self.tgt_ne_m[i] = (north, east)
            self.tgt_alt_m[i] = alt
            radius = abs(item.param3) if item.param3 else self.loiter_radius_m[i]
            self.orbit_radius_m[i] = radius
            self.clockwise[i] = item.param3 >= 0
            if item.command == NAV_LOITER_TIME:
                self.item_duration_s[i] = max(item.param1, 0.0)
            elif item.command == NAV_LOITER_TURNS:
                speed = max(self.cruise_speed_m_s[i], self.params.v_min_m_s[i])
                self.item_duration_s[i] = max(item.param1, 0.0) * 2 * math.pi * radius / speed
            else:
                self.item_duration_s[i] = np.inf
        elif item.command == NAV_LAND:
            point = self.home_ned_m[i, :2] if item.x == 0 and item.y == 0 else (north, east)
            self.tgt_ne_m[i] = point
            self.tgt_alt_m[i] = -self.state[i, DOWN]
            self.guide[i] = G_LAND if not self.on_ground[i] else G_GROUND
        elif item.command == NAV_RETURN_TO_LAUNCH:
            self.mission_done[i] = True
            self.set_mode(i, RTL, by_user=False)

    # ---- physics ---------------------------------------------------------------------------------
    def _launch(self, i: int) -> None:
        self.on_ground[i] = False
        fp = self.params.flight_path_max_rad[i]
        self.state[i, V] = self.params.v_min_m_s[i]
        self.state[i, GAMMA] = 0.5 * fp
        self.state[i, DOWN] = -1.0
        self.takeoff_chi[i] = self.state[i, CHI]
        if self.guide[i] not in (G_TAKEOFF, G_LAND):
            self.tgt_alt_m[i] = max(self.tgt_alt_m[i], self.takeoff_alt_m[i])
        self.text(i, "launched")

    def _touchdown(self, i: int) -> None:
        self.on_ground[i] = True
        self.state[i, V] = 0.0
        self.state[i, GAMMA] = 0.0
        self.state[i, DOWN] = 0.0
        self.guide[i] = G_GROUND
        self.text(i, "landed")
        if self.mode[i] == MISSION:
            self.mission_done[i] = True
            self.emit(i, "reached", int(self.mission_seq[i]))
        if self.armed[i]:
            self.armed[i] = False
            self.emit(i, "armed", False)

    def _offboard_guidance(self, t_s: float, guide: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per-step OFFBOARD choices: setpoint, centre fallback (6.2.5.3) or failsafe hold."""
        off = self.mode == OFFBOARD
        if not off.any():
            self.fallback_follow[:] = False
            return off, off
        last = np.maximum(self.sp_time_s, self.offboard_entered_s)
        fresh = (t_s - last) <= self.offboard_loss_s
        ctr = self.centre.fresh(t_s, self.centre_timeout_s)
        for i in each(off & ~fresh & ~ctr):
            self.offboard_lost[i] += 1
            self.text(i, "offboard setpoints lost: hold", mavlink.MAV_SEVERITY_WARNING)
            self.set_mode(i, HOLD, by_user=False)
            guide[i] = self.guide[i]
        off = self.mode == OFFBOARD
        use_sp = off & fresh
        guide[use_sp & ((self.sp_kind == SP_VEL) | (self.sp_kind == SP_ACC))] = G_VEL
        guide[use_sp & (self.sp_kind == SP_POS)] = G_ORBIT
        fb = off & ~fresh & ctr
        start = fb & ~self.fallback_follow
        self.tgt_alt_m[start] = -self.state[start, DOWN]
        self.fallback_follow = fb
        guide[fb] = G_FOLLOW
        return use_sp, fb

    def step(self, t_s: float, dt_s: float) -> None:
        """Advance every UAV to simulated time t_s (one physics step of dt_s)."""
        self.t_s = t_s
        self._failsafe_step()
        guide = self.guide.copy()
        use_sp, _ = self._offboard_guidance(t_s, guide)
        for i in each(self.on_ground & self.armed & (guide != G_GROUND)):
            self._launch(i)
        p, x = self.params, self.state
        fp = p.flight_path_max_rad
        v = x[:, V]
        centre_ne = self.tgt_ne_m.copy()
        alt_t = self.tgt_alt_m.copy()
        radius = self.orbit_radius_m.copy()
        pos_sp = use_sp & (self.sp_kind == SP_POS)
        centre_ne[pos_sp] = self.sp_pos_ned_m[pos_sp, :2]
        alt_t[pos_sp] = -self.sp_pos_ned_m[pos_sp, 2]
        radius[pos_sp] = self.loiter_radius_m[pos_sp]
        turn_r = v / np.maximum(turn_rate_limit_rad_s(x, p), 1e-6)
        cruise = fast_clip(self.cruise_speed_m_s, p.v_min_m_s, p.v_max_m_s)

        v_c, gamma_c, chi_c = cruise.copy(), climb_gamma(x, alt_t, fp), x[:, CHI].copy()

        def put(mask: np.ndarray, vv: np.ndarray, gg: np.ndarray, cc: np.ndarray) -> None:
            v_c[mask], gamma_c[mask], chi_c[mask] = vv[mask], gg[mask], cc[mask]

        orbit = guide == G_ORBIT
        if orbit.any():
            r_eff = np.maximum(radius, 1.1 * turn_r)
            put(orbit, *uav_orbit(x, centre_ne, r_eff, alt_t, cruise, self.clockwise, fp))
        goto = guide == G_GOTO
        goto_d = np.full(self.n, np.inf)
        if goto.any():
            gv, gg, gc, goto_d = uav_goto(x, centre_ne, alt_t, cruise, fp)
            put(goto, gv, gg, gc)
        vel_mask = guide == G_VEL
        if vel_mask.any():
            vel_sp = np.where(
                (self.sp_kind == SP_ACC)[:, None],
                self.velocity_ned_m_s() + self.sp_acc_ned_m_s2 * 1.0,
                self.sp_vel_ned_m_s,
            )
            put(vel_mask, *uav_velocity(x, vel_sp, fp))
        follow = guide == G_FOLLOW
        if np.any(follow):
            self._follow(t_s, follow, x, alt_t, turn_r, v_c, gamma_c, chi_c)
        tko = guide == G_TAKEOFF
        if tko.any():
            alt = -x[:, DOWN]
            below = alt < self.tgt_alt_m - 30.0
            climb = np.where(below, 0.75 * fp, climb_gamma(x, self.tgt_alt_m, fp))
            v_c[tko], gamma_c[tko], chi_c[tko] = cruise[tko], climb[tko], self.takeoff_chi[tko]
        land = guide == G_LAND
        if np.any(land):
            r_land = np.maximum(self.loiter_radius_m, 1.1 * turn_r)
            lv, _, lc = uav_orbit(x, self.tgt_ne_m, r_land, alt_t, p.v_min_m_s, self.clockwise, fp)
            d_land = np.hypot(x[:, NORTH] - self.tgt_ne_m[:, 0], x[:, EAST] - self.tgt_ne_m[:, 1])
            low = np.where(d_land < 1.5 * r_land, -10.0, self.tgt_alt_m)
            lg = np.maximum(climb_gamma(x, low, fp), -GLIDE_RAD)
            v_c[land], gamma_c[land], chi_c[land] = lv[land], lg[land], lc[land]

        air = ~self.on_ground
        old = x.copy()
        if np.all(air):
            t, n, mu = velocity_vector_control(x, v_c, gamma_c, chi_c, p)
            self.state = step_uav(x, t, n, mu, dt_s, p)
        elif np.any(air):
            idx = np.flatnonzero(air)
            sub_p = p.subset(idx)
            t = np.zeros(self.n)
            n = np.ones(self.n)
            mu = np.zeros(self.n)
            t[idx], n[idx], mu[idx] = velocity_vector_control(
                x[idx], v_c[idx], gamma_c[idx], chi_c[idx], sub_p
            )
            self.state[idx] = step_uav(x[idx], t[idx], n[idx], mu[idx], dt_s, sub_p)
        else:
            t, n, mu = np.zeros(self.n), np.ones(self.n), np.zeros(self.n)
        x = self.state
        self.rates[:, 0] = (mu - self.bank_rad) / dt_s
        self.rates[:, 1] = (x[:, GAMMA] - old[:, GAMMA]) / dt_s
        self.rates[:, 2] = ((x[:, CHI] - old[:, CHI] + np.pi) % (2 * np.pi) - np.pi) / dt_s
        self.thrust_n, self.load_factor, self.bank_rad = t, n, mu
        self._battery_step(dt_s)
        self._events_after_step(t_s, guide, goto_d, turn_r)

    def _follow(
        self,
        t_s: float,
        mask: np.ndarray,
        x: np.ndarray,
        alt_t: np.ndarray,
        turn_r: np.ndarray,
        v_c: np.ndarray,
        gamma_c: np.ndarray,
        chi_c: np.ndarray,
    ) -> None:
        """6.2.3 track-hovering: go to the centre beyond 3 r, else circle it at r and follow it."""
        p = self.params
        fp = p.flight_path_max_rad
        pos, vel = self.centre.predict(t_s, self.centre_timeout_s)
        has = np.isfinite(self.centre.stamp_s)
        centre = np.where(has[:, None], pos[:, :2], self.tgt_ne_m)
        cvel = np.where(has[:, None], vel[:, :2], 0.0)
        r = np.maximum(self.follow_radius_m, 1.05 * turn_r)
        d = np.hypot(x[:, NORTH] - centre[:, 0], x[:, EAST] - centre[:, 1])
        far = d > 3.0 * r
        ov, og, oc = uav_orbit(x, centre, r, alt_t, p.v_min_m_s, self.clockwise, fp, cvel)
        gv, gg, gc, _ = uav_goto(x, centre, alt_t, np.maximum(x[:, V], self.cruise_speed_m_s), fp)
        vv = np.where(far, gv, ov)
        gm = np.where(far, gg, og)
        cm = np.where(far, gc, oc)
        v_c[mask], gamma_c[mask], chi_c[mask] = vv[mask], gm[mask], cm[mask]

    def _events_after_step(
        self, t_s: float, guide: np.ndarray, goto_d: np.ndarray, turn_r: np.ndarray
    ) -> None:
        x = self.state
        alt = -x[:, DOWN]
        for i in each(~self.on_ground & (x[:, DOWN] > 0.0)):
            if guide[i] == G_LAND:
                self._touchdown(i)
            else:
                self.ground_strikes[i] += 1
                x[i, DOWN] = 0.0
                x[i, GAMMA] = max(x[i, GAMMA], 0.0)
        land_low = (guide == G_LAND) & ~self.on_ground & (alt <= 0.5)
        for i in each(land_low):
            self._touchdown(i)
        mission = self.mode == MISSION
        acc = np.maximum(self.acceptance_radius_m, turn_r)
        for i in each(mission & (guide == G_GOTO) & (goto_d < acc)):
            self._advance_mission(i)
        done_climb = (guide == G_TAKEOFF) & (alt >= self.tgt_alt_m - TAKEOFF_DONE_M)
        for i in each(done_climb & ~self.on_ground):
            if self.mode[i] == MISSION:
                self._advance_mission(i)
            elif self.mode[i] == TAKEOFF:
                self.text(i, "takeoff complete")
                self.set_mode(i, HOLD, by_user=False)
        timed = mission & (guide == G_ORBIT) & ~np.isnan(self.item_duration_s)
        if np.any(timed):
            r_eff = np.maximum(self.orbit_radius_m, 1.1 * turn_r)
            d = np.hypot(x[:, NORTH] - self.tgt_ne_m[:, 0], x[:, EAST] - self.tgt_ne_m[:, 1])
            arrive = timed & np.isnan(self.item_arrived_s) & (d < 1.2 * r_eff)
            self.item_arrived_s[arrive] = t_s
            over = timed & ((t_s - self.item_arrived_s) >= self.item_duration_s)
            for i in each(over):
                self._advance_mission(i)

"""The flocking mission's decisions, with no I/O: used by the direct engine and the MAVLink
planner loop alike.

Every period T = delta the control center
1. merges the UGV reports into its status buffer (6.2.5.1: newest per UGV by vehicle stamp)
   and measures the downlink delay from the executed-plan ids the rovers report;
2. with delay compensation, carries each UGV's state from its stamp forward by replaying the
   plans it was sent through a replica of its input buffer, to the first instant the new plan
   can take effect (now + m T, m = floor(tau_cg / T) + 1, 0 without delay); the first m
   elements of the new sequence are "committed": what each rover executes anyway from the
   plans it holds, so the sequence is consistent however late within m T it arrives;
   without compensation the states are used as received and m = 0;
3. plans the horizon (RHC with the configured optimizer, or the APF baseline) against the
   virtual leader's *planned path*, warm-started from the previous plan;
4. returns, per UGV, the whole sequence (t0 = now, dt = T, `cfg.sequence_length` elements:
   committed, optimized, leader feed-forward padding; 6.2.5.2) and the group centre to
   broadcast to the UAVs (6.2.5.3).
UAV guidance (6.28) is a separate call so it can run at its own rate, on the control center or
on each UAV with its own centre buffer.

The chapter describes the compensation only in prose and figures; this scheme is our reading
of its intent (the measured comparison with compensation off is in the README).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import FlockingConfig
from gcs.config.vehicles import UavFleetConfig, UgvFleetConfig
from gcs.domain.protocol import MAX_SEQUENCE_ELEMENTS
from gcs.swarm.flocking.apf import ApfPlanner
from gcs.swarm.flocking.delay_buffers import (
    BufferMode,
    DownlinkDelayEstimator,
    FleetInputBuffer,
    StatusBuffer,
    UgvCentre,
    UgvStatus,
    predict_to,
)
from gcs.swarm.flocking.leader import LeaderPath
from gcs.swarm.flocking.rhc import RhcPlanner, shift_plan
from gcs.swarm.flocking.uav_guidance import GuidanceParams, UavCommand, guide_uavs
from gcs.swarm.flocking.uav_prediction import CommandHistory, UavModel, predict_states

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

_LEAD_TOLERANCE = 0.2  # periods: a smaller measured delay is taken as none


@dataclass(frozen=True)
class UgvPlan:
    """One control step's output. acc_ne_m_s2[k, l] is UGV ids[k]'s element l, valid on
    [t0_s + l dt_s, t0_s + (l + 1) dt_s) of vehicle time. The first `lead_steps` elements are
    the committed ones; predicted_* are the states the optimization started from (at
    t0_s + lead_steps dt_s); `centre` is the group centre to send to the UAVs."""

    plan_id: int
    t0_s: float
    dt_s: float
    ids: IntArray
    acc_ne_m_s2: Array
    centre: UgvCentre
    lead_steps: int
    predicted_pos_ne_m: Array
    predicted_vel_ne_m_s: Array
    leader_pos_ne_m: Array
    leader_vel_ne_m_s: Array
    cost: float
    optimizer: str
    compute_s: float
    compute_cpu_s: float = float("nan")  # process CPU time: wall time lies on a shared host


@dataclass(frozen=True)
class UavStates:
    """UAV ids (M,) and states (M, 6) [v, gamma, chi, north, east, down]."""

    ids: IntArray
    state: Array

    def __post_init__(self) -> None:
        if np.shape(self.state) != (len(self.ids), 6):
            raise ValueError(
                f"UavStates.state must be ({len(self.ids)}, 6), got {np.shape(self.state)}"
            )


class FlockingController:
    """Plans the UGVs and guides the UAVs; deterministic for a seed."""

    def __init__(
        self, cfg: FlockingConfig, ugv: UgvFleetConfig, uav: UavFleetConfig, seed: int
    ) -> None:
        self.cfg = cfg
        self.ugv_cfg = ugv
        self.accel_max_m_s2 = ugv.accel_max_m_s2
        self.speed_max_m_s = ugv.speed_max_m_s
        self.leader = LeaderPath.from_config(cfg.leader)
        self.guidance = GuidanceParams.from_config(cfg.uav, uav.airframe)
        self.uav_model = UavModel.from_airframe(uav.airframe)
        self.uav_commands = CommandHistory()
        self.planner: RhcPlanner | ApfPlanner
        if cfg.optimizer == "apf":
            self.planner = ApfPlanner(cfg, ugv.accel_max_m_s2, ugv.speed_max_m_s)
        else:
            self.planner = RhcPlanner(cfg, ugv.accel_max_m_s2, ugv.speed_max_m_s, seed)
        self.status = StatusBuffer()
        self.delay = DownlinkDelayEstimator(
            cfg.initial_downlink_delay_s, uninformed_s=cfg.assumed_downlink_delay_s or 0.0
        )
        self.plan_id = 0
        self._last_start_s = 0.0
        self._last: UgvPlan | None = None
        self._replica: FleetInputBuffer | None = None
        self._replica_ids: IntArray = np.zeros(0, dtype=np.int64)

    @property
    def last_plan(self) -> UgvPlan | None:
        """The most recent plan (None before the first)."""
        return self._last

    def leader_state(self, t_s: float | Array) -> tuple[Array, Array]:
        """The virtual leader's planned position and velocity at t_s."""
        return self.leader.state(t_s)

    def ingest(self, status: UgvStatus) -> int:
        """Take UGV reports as they arrive (status buffer and downlink-delay estimate)."""
        self.delay.observe(status)
        return self.status.update(status)

    def lead_steps(self) -> int:
        """m: periods of the new plan to commit (0 without compensation or delay).

        m = floor(tau / T) + 1 makes the plan arrive strictly inside its committed part, where
        it agrees with the plans the rover already holds, so the exact arrival instant (known
        only to a telemetry period) cannot make prediction and execution disagree; measured
        delays below `_LEAD_TOLERANCE` T count as none. Capped so the sequence fits one
        SWARM_ACCEL_SEQUENCE (8 elements).
        """
        if not self.cfg.delay_compensation:
            return 0
        ratio = self.delay.estimate_s() / self.cfg.period_s
        m = 0 if ratio < _LEAD_TOLERANCE else math.floor(ratio) + 1
        return int(np.clip(m, 0, self.cfg.max_lead_steps))

    def plan_ugvs(self, now_s: float, status: UgvStatus | None = None) -> UgvPlan:
        """One control step at now_s for every UGV the status buffer holds (or `status` lists).

        With compensation the sequence is [m committed elements, K optimized, extension]: the
        first m are what each rover executes anyway until this plan arrives (from the plans
        it holds), and the optimization starts from the state predicted at now + m T, so the
        plan is consistent whether it arrives early or late (6.2.5).
        """
        started, started_cpu = time.perf_counter(), time.process_time()
        if status is not None:
            self.ingest(status)
        ids = None if status is None else np.asarray(status.ids, dtype=np.int64)
        held = self.status.snapshot(ids)
        if len(held.ids) == 0:
            raise ValueError("plan_ugvs needs at least one UGV status")
        replica = self._replica_for(held.ids)
        replica.reestimate_availability(self.delay.estimate_s())
        dt = self.cfg.period_s
        committed_list: list[Array] = []
        for k in range(self.lead_steps()):
            acc_k, covered, _, _ = replica.select(now_s + (k + 0.5) * dt)
            if not covered.all():
                break  # nothing planned there yet: optimize it instead of committing
            committed_list.append(acc_k)
        m = len(committed_list)
        t_start = now_s + m * dt
        if self.cfg.delay_compensation:
            pos, vel = predict_to(held, t_start, replica, self.accel_max_m_s2, self.speed_max_m_s)
            committed = np.stack(committed_list) if m else np.zeros((0, len(held.ids), 2))
        else:
            pos, vel = held.pos_ne_m.copy(), held.vel_ne_m_s.copy()
            committed = np.zeros((0, len(held.ids), 2))

        def leader(t_rel: Array) -> tuple[Array, Array]:
            return self.leader.state(t_start + np.asarray(t_rel))

        length = self.cfg.sequence_length
        if isinstance(self.planner, ApfPlanner):
            res = self.planner.plan(pos, vel, leader, steps=length - m)
            optimized = res.acc_ne_m_s2
        else:
            res = self.planner.plan(
                pos, vel, leader, warm_start=self._warm_start(t_start, held.ids)
            )
            optimized = self._extend(res.acc_ne_m_s2, t_start, length - m)
        acc = np.concatenate([committed, optimized], axis=0)
        self.plan_id += 1
        self.delay.sent(self.plan_id, now_s)
        acc_by_ugv = np.ascontiguousarray(np.swapaxes(acc, 0, 1))  # (N, L, 2)
        available = now_s + self.delay.estimate_s()
        rows = np.arange(len(held.ids))
        replica.push_rows(rows, self.plan_id, now_s, dt, acc_by_ugv, available_s=available)
        lp, lv = self.leader.state(now_s)
        if self.cfg.delay_compensation:
            centre = UgvCentre(pos.mean(axis=0), vel.mean(axis=0), float(t_start))
        else:
            centre = UgvCentre(pos.mean(axis=0), vel.mean(axis=0), float(now_s))
        plan = UgvPlan(
            plan_id=self.plan_id,
            t0_s=float(now_s),
            dt_s=dt,
            ids=held.ids.copy(),
            acc_ne_m_s2=acc_by_ugv,
            centre=centre,
            lead_steps=m,
            predicted_pos_ne_m=pos,
            predicted_vel_ne_m_s=vel,
            leader_pos_ne_m=np.asarray(lp),
            leader_vel_ne_m_s=np.asarray(lv),
            cost=res.cost,
            optimizer=res.optimizer,
            compute_s=time.perf_counter() - started,
            compute_cpu_s=time.process_time() - started_cpu,
        )
        self._last = plan
        self._last_start_s = t_start
        return plan

    def guide_uavs(
        self,
        now_s: float,
        uavs: UavStates,
        centre: UgvCentre | Sequence[UgvCentre | None] | None,
        stamps_s: Array | None = None,
        downlink_s: Array | None = None,
    ) -> UavCommand:
        """Velocity-vector commands for the UAVs given the centre each one knows.

        With delay compensation the centre is extrapolated from its stamp (6.2.5.3). Where the
        states carry their own stamps (stamps_s, mission time; telemetry over a network), each
        is first carried forward to when the new command takes effect, now + downlink_s,
        through the commands already sent (uav_prediction: a Smith predictor; without it the
        orbit over the UGVs widens with the round-trip delay), and the centre is extrapolated
        to that same time. A UAV with no centre holds its course.
        """
        m = len(uavs.ids)
        centres = [centre] * m if centre is None or isinstance(centre, UgvCentre) else list(centre)
        if len(centres) != m:
            raise ValueError(f"guide_uavs got {len(centres)} centres for {m} UAVs")
        state = np.asarray(uavs.state, dtype=float)
        ids = np.asarray(uavs.ids, dtype=np.int64)
        t_act = np.full(m, now_s)
        if stamps_s is not None and self.cfg.uav.predict_states and m:
            down = np.zeros(m) if downlink_s is None else np.asarray(downlink_s, dtype=float)
            t_act = now_s + down
            cmd_t, cmd = self.uav_commands.arrays(ids)
            state = predict_states(
                state, np.asarray(stamps_s, dtype=float), t_act, cmd_t, cmd, down, self.uav_model
            )
        cp = np.zeros((m, 2))
        cv = np.zeros((m, 2))
        known = np.ones(m, dtype=bool)
        for k, c in enumerate(centres):
            if c is None:
                known[k] = False
                continue
            if self.cfg.delay_compensation:
                cp[k], cv[k] = c.predict(float(t_act[k]))
            else:
                cp[k], cv[k] = c.pos_ne_m, c.vel_ne_m_s
        # Unknown centre: aim the guidance at a point far ahead on the current course.
        ahead = 10.0 * self.guidance.r_circle_m
        cp[~known] = state[~known, 3:5] + ahead * np.stack(
            [np.cos(state[~known, 2]), np.sin(state[~known, 2])], axis=-1
        )
        out = guide_uavs(state, cp, cv, self.guidance, priority=ids)
        if stamps_s is not None:
            self.uav_commands.record(
                ids, now_s, np.column_stack([out.speed_m_s, out.gamma_rad, out.chi_rad])
            )
        return out

    def _replica_for(self, ids: IntArray) -> FleetInputBuffer:
        """The control center's model of the UGVs' input buffers, rebuilt if the fleet changed."""
        if self._replica is None or not np.array_equal(ids, self._replica_ids):
            old, old_ids = self._replica, self._replica_ids
            mode: BufferMode = "timed" if self.cfg.delay_compensation else "first"
            # Enough history to replay from the oldest stamp we may predict from.
            slots = 2 * self.cfg.n_tau + 4
            new = FleetInputBuffer(len(ids), slots, MAX_SEQUENCE_ELEMENTS, mode)
            if old is not None:
                where = {int(u): r for r, u in enumerate(old_ids)}
                for row, uid in enumerate(ids):
                    r = where.get(int(uid))
                    if r is not None:
                        new.plan_id[row] = old.plan_id[r]
                        new.t0_s[row] = old.t0_s[r]
                        new.dt_s[row] = old.dt_s[r]
                        new.length[row] = old.length[r]
                        new.acc[row] = old.acc[r]
                        new.available_s[row] = old.available_s[r]
            self._replica, self._replica_ids = new, ids.copy()
        return self._replica

    def _warm_start(self, t_start: float, ids: IntArray) -> Array | None:
        """The previous optimized horizon, mapped by UGV id and shifted to t_start."""
        last = self._last
        if last is None:
            return None
        k = self.cfg.horizon_steps
        m = last.lead_steps
        blocks = round((t_start - self._last_start_s) / last.dt_s)
        prev = np.swapaxes(last.acc_ne_m_s2[:, m : m + k], 0, 1)  # (K, N_prev, 2)
        prev = shift_plan(prev, blocks)
        where = {int(u): r for r, u in enumerate(last.ids)}
        out = np.zeros((k, len(ids), 2))
        for row, uid in enumerate(ids):
            r = where.get(int(uid))
            if r is not None:
                out[:, row] = prev[:, r]
        return out

    def _extend(self, acc: Array, now_s: float, length: int) -> Array:
        """Pad an optimized horizon (K, N, 2) to `length` elements with the leader's own
        acceleration (feed-forward: the flock keeps turning with the leader while a late plan
        is awaited)."""
        k = acc.shape[0]
        if length <= k:
            return acc[:length]
        t = now_s + self.cfg.period_s * (np.arange(k, length) + 0.5)
        lead = self.leader.acceleration(t)  # (L - K, 2)
        pad = np.broadcast_to(lead[:, None, :], (length - k, acc.shape[1], 2))
        return np.concatenate([acc, pad], axis=0)

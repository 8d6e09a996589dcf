"""Mission time: seconds since the fleet was taken, pauses excluded, on the fleet's own clock.

Mission time advances with the vehicles' clocks, not the control center's: a simulator that
cannot hold its time scale on a loaded machine runs slower than our scaled wall clock, and a
virtual leader on our clock would run away from a flock that physically cannot follow. So
each vehicle's clock is tied to mission time once (t0 per vehicle, from its time-sync offset:
mission t = vehicle t - t0_v - paused), statuses and plans convert exactly through it, and
"now" is the reference vehicle's clock now. Without any vehicle clock (no time sync yet) it
falls back to this process's simulated time.

The wall-clock anchor (Unix time of t = 0 and the paused seconds) is what survives a crash:
a restarted control center puts the mission back on the same clock while the fleet kept
flying, re-tying each vehicle at its elapsed time.
"""

from __future__ import annotations

import time

from gcs.domain.ids import VehicleId
from gcs.services.control_center import ControlCenter
from gcs.services.fleet_store import FleetEvent
from gcs.services.mission_sink import MissionSink, NullSink, RecoveryInfo


class MissionClock:
    """now() in mission seconds; conversions between mission time and each vehicle's clock."""

    def __init__(self, cc: ControlCenter, sink: MissionSink | None = None) -> None:
        self.cc = cc
        self.sink: MissionSink = sink or NullSink()
        self._t0_v: dict[VehicleId, float] = {}
        self._ref: VehicleId | None = None
        self._local_t0: float | None = None
        self._paused_s = 0.0  # mission-clock seconds spent paused
        self._paused_raw: float | None = None  # raw time the current pause began
        self._last = 0.0
        self.started_wall: float | None = None
        self.paused_total_s = 0.0
        self.paused_at_wall: float | None = None
        cc.store.on_event(self._on_event)

    def close(self) -> None:
        """Stop listening to fleet events."""
        self.cc.store.off_event(self._on_event)

    def _on_event(self, ev: FleetEvent) -> None:
        if ev.kind == "rebooted" and ev.vehicle is not None:
            self._t0_v.pop(ev.vehicle, None)  # its clock restarted: tie it again on next use
            if self._ref == ev.vehicle:
                self._ref = None

    # -- state ---------------------------------------------------------------------------------
    @property
    def started(self) -> bool:
        """Whether mission time runs (or is paused)."""
        return self._local_t0 is not None

    @property
    def paused(self) -> bool:
        """Whether mission time is stopped."""
        return self._paused_raw is not None

    def _raw(self, at_s: float | None = None) -> float:
        """Mission seconds including pauses, on the reference vehicle's clock if any."""
        if self._local_t0 is None:
            return 0.0
        for vid in self._candidates():
            vn = self.cc.vehicle_now(vid, at_s)
            if vn is not None:
                self._ref = vid
                return vn - self._t0_v[vid]
        t = self.cc.clock.now_s() if at_s is None else at_s
        return t - self._local_t0

    def _candidates(self) -> list[VehicleId]:
        if self._ref is not None and self._ref in self._t0_v:
            return [self._ref, *(v for v in self._t0_v if v != self._ref)]
        return list(self._t0_v)

    def start(self, vehicles: list[VehicleId]) -> None:
        """Mission time 0 is now; tie every given vehicle's clock to it."""
        self._local_t0 = self.cc.clock.now_s()
        self.started_wall = time.time()
        for vid in vehicles:
            self.join(vid, raw_now=0.0)
        self._persist()

    def recover(self, info: RecoveryInfo, vehicles: list[VehicleId]) -> None:
        """Continue a mission clock recorded by a previous control center."""
        elapsed = info.elapsed_s()
        self._local_t0 = self.cc.clock.now_s() - elapsed - info.paused_total_s
        self.started_wall = info.started_wall
        self.paused_total_s = info.paused_total_s
        self.paused_at_wall = info.paused_at_wall
        self._paused_s = info.paused_total_s
        for vid in vehicles:
            self.join(vid, raw_now=elapsed + info.paused_total_s)
        if info.paused_at_wall is not None:
            self._paused_raw = elapsed + info.paused_total_s

    def join(self, vid: VehicleId, raw_now: float | None = None) -> bool:
        """Tie a vehicle's clock (a newcomer, or one back from a reboot) to mission time."""
        vn = self.cc.vehicle_now(vid)
        if vn is None:
            return False
        self._t0_v[vid] = vn - (self._raw() if raw_now is None else raw_now)
        return True

    # -- time ----------------------------------------------------------------------------------
    def now(self, at_s: float | None = None) -> float:
        """Mission seconds now (monotonic), or at this process's simulated time at_s."""
        raw = self._raw(at_s) if self._paused_raw is None else self._paused_raw
        t = raw - self._paused_s
        if at_s is None:
            t = max(t, self._last)  # a fresher clock estimate must not make time run back
            self._last = t
        return t

    def vehicle_to_mission(self, vid: VehicleId, vehicle_t_s: float) -> float:
        """A vehicle-clock time as mission time."""
        if vid not in self._t0_v and not self.join(vid):
            off = self.cc.store.record(vid)
            offset = (
                off.clock_offset_s if off is not None and off.clock_offset_s is not None else 0.0
            )
            return self.now(vehicle_t_s + offset)
        return vehicle_t_s - self._t0_v[vid] - self._paused_s

    def mission_to_vehicle(self, vid: VehicleId, mission_t_s: float) -> float | None:
        """A mission time on a vehicle's clock (None if it cannot be tied yet)."""
        if vid not in self._t0_v and not self.join(vid):
            return None
        return mission_t_s + self._t0_v[vid] + self._paused_s

    def pause(self) -> None:
        """Stop mission time."""
        if self._paused_raw is None:
            self._paused_raw = self._raw()
            self.paused_at_wall = time.time()
            self._persist()

    def resume(self) -> None:
        """Restart mission time."""
        if self._paused_raw is not None:
            self._paused_s += self._raw() - self._paused_raw
            self._paused_raw = None
        if self.paused_at_wall is not None:
            self.paused_total_s = self._paused_s
            self.paused_at_wall = None
        self._persist()

    def _persist(self) -> None:
        if self.started_wall is not None:
            self.sink.clock(self.started_wall, self.paused_total_s, self.paused_at_wall)

"""Mission time: seconds since the fleet was taken, pauses excluded, anchored in wall time.

The simulated clock of this process gives precise intervals; the wall-clock anchor (Unix
time of t = 0 and the paused seconds) is what survives a crash, so a restarted control center
can put the mission back on the same clock while the fleet kept flying.
"""

from __future__ import annotations

import time

from gcs.clock import SimClock
from gcs.services.mission_sink import MissionSink, NullSink, RecoveryInfo


class MissionClock:
    """now() in mission seconds; to_control_center() maps back to this process's sim time."""

    def __init__(self, clock: SimClock, sink: MissionSink | None = None) -> None:
        self.clock = clock
        self.sink: MissionSink = sink or NullSink()
        self._t0: float | None = None
        self._paused_local = 0.0
        self._paused_local_at: float | None = None
        self.started_wall: float | None = None
        self.paused_total_s = 0.0
        self.paused_at_wall: float | None = None

    @property
    def started(self) -> bool:
        """Whether mission time runs (or is paused)."""
        return self._t0 is not None

    @property
    def paused(self) -> bool:
        """Whether mission time is stopped."""
        return self._paused_local_at is not None

    def start(self) -> None:
        """Mission time 0 is now."""
        self._t0 = self.clock.now_s()
        self.started_wall = time.time()
        self._persist()

    def recover(self, info: RecoveryInfo) -> None:
        """Continue a mission clock recorded by a previous control center."""
        self._t0 = self.clock.now_s() - info.elapsed_s()
        self.started_wall = info.started_wall
        self.paused_total_s = info.paused_total_s
        self.paused_at_wall = info.paused_at_wall
        if info.paused_at_wall is not None:
            self._paused_local_at = self.clock.now_s()

    def now(self, at_s: float | None = None) -> float:
        """Mission seconds at this process's simulated time at_s (default: now)."""
        if self._t0 is None:
            return 0.0
        t = self.clock.now_s() if at_s is None else at_s
        held = self._paused_local + (
            0.0 if self._paused_local_at is None else t - self._paused_local_at
        )
        return t - self._t0 - held

    def to_control_center(self, mission_t_s: float) -> float:
        """This process's simulated time of a mission time (valid while running)."""
        assert self._t0 is not None
        return mission_t_s + self._t0 + self._paused_local

    def pause(self) -> None:
        """Stop mission time."""
        if self._paused_local_at is None:
            self._paused_local_at = self.clock.now_s()
            self.paused_at_wall = time.time()
            self._persist()

    def resume(self) -> None:
        """Restart mission time."""
        if self._paused_local_at is not None:
            self._paused_local += self.clock.now_s() - self._paused_local_at
            self._paused_local_at = None
        if self.paused_at_wall is not None:
            self.paused_total_s += (time.time() - self.paused_at_wall) * self.clock.time_scale
            self.paused_at_wall = None
        self._persist()

    def _persist(self) -> None:
        if self.started_wall is not None:
            self.sink.clock(self.started_wall, self.paused_total_s, self.paused_at_wall)

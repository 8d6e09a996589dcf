"""Simulated time for the control center: wall-clock monotonic time scaled by time_scale.

Vehicles integrate in simulated time and stamp MAVLink with it; the control center runs its
loops (control period, liveness, setpoint rates) on the same scale, so a run at time_scale 10
behaves like the real-time run, ten times faster.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable


class SimClock:
    """now_s() = (monotonic - t0) * time_scale; sleep()/sleep_until() in simulated seconds."""

    def __init__(self, time_scale: float = 1.0, monotonic: Callable[[], float] = time.monotonic):
        if time_scale <= 0:
            raise ValueError(f"time_scale must be > 0, got {time_scale}")
        self.time_scale = float(time_scale)
        self._mono = monotonic
        self._t0 = monotonic()

    def now_s(self) -> float:
        """Simulated seconds since this clock started."""
        return (self._mono() - self._t0) * self.time_scale

    def wall_s(self, sim_s: float) -> float:
        """Wall-clock seconds that `sim_s` simulated seconds take."""
        return sim_s / self.time_scale

    async def sleep(self, sim_s: float) -> None:
        """Sleep for simulated seconds."""
        await asyncio.sleep(max(0.0, sim_s / self.time_scale))

    async def sleep_until(self, sim_t_s: float) -> None:
        """Sleep until the simulated time reaches sim_t_s (returns at once if past)."""
        await asyncio.sleep(max(0.0, (sim_t_s - self.now_s()) / self.time_scale))

"""Keep mission vehicles in OFFBOARD: re-engage after a setpoint gap dropped them to HOLD.

PX4 (and our simulated autopilot) leaves offboard for hold when setpoints stop for 0.5 s of
vehicle time. At high time scales on a loaded machine a stall of a few tens of milliseconds
is enough. The mission loop keeps streaming, so the right response is to notice the mode
change in the heartbeat and ask for OFFBOARD again, counting each re-engagement.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable

from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState
from gcs.services.control_center import ControlCenter

log = logging.getLogger(__name__)


class OffboardKeeper:
    """Watches the given vehicles' modes and re-requests OFFBOARD while active."""

    def __init__(
        self,
        cc: ControlCenter,
        vehicles: Callable[[], list[VehicleId]],
        active: asyncio.Event,
        period_s: float = 1.0,
    ) -> None:
        self.cc = cc
        self.vehicles = vehicles
        self.active = active
        self.period_s = period_s
        self.reengaged: dict[VehicleId, int] = {}

    async def run(self) -> None:
        """Loop until cancelled."""
        while True:
            await self.active.wait()
            await self.cc.clock.sleep(self.period_s)
            if not self.active.is_set():
                continue
            dropped, disarmed = [], []
            for vid in self.vehicles():
                s = self.cc.store.state(vid)
                if s is None or s.link_state != LinkState.CONNECTED:
                    continue
                if not s.armed:
                    disarmed.append(vid)  # came back from a failure (rovers disarm)
                if s.mode != "OFFBOARD" or not s.armed:
                    dropped.append(vid)
            if not dropped:
                continue
            for vid in dropped:
                self.reengaged[vid] = self.reengaged.get(vid, 0) + 1
            log.warning("re-engaging OFFBOARD for %s", ", ".join(map(str, dropped)))
            if disarmed:
                await self.cc.commander.arm(disarmed)
            await self.cc.commander.set_mode(dropped, "OFFBOARD")

    @property
    def total(self) -> int:
        """Re-engagements so far."""
        return sum(self.reengaged.values())

"""Clock offsets between the control center and each vehicle, by MAVLink TIMESYNC.

Plans are stamped in vehicle time and statuses arrive in vehicle time, so delay compensation
needs offset = control-center time - vehicle time. Ingest seeds it with the minimum of
(receipt time - message time), which carries the smallest uplink delay in it; TIMESYNC
round trips remove that bias when the two directions are delayed alike: offset =
(ts1 + rtt/2) - tc1. The sample with the smallest round trip in a sliding window wins.
"""

from __future__ import annotations

import asyncio
import contextlib
from collections import deque

from gcs.clock import SimClock
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState
from gcs.link.codec import MAVLinkMessage
from gcs.link.dialect import swarmgcs as mav
from gcs.services.commander import Sender
from gcs.services.fleet_store import FleetStore
from gcs.services.ingest import Ingest


class TimeSync:
    """Sends TIMESYNC requests and turns replies into per-vehicle clock offsets."""

    def __init__(
        self,
        store: FleetStore,
        ingest: Ingest,
        sender: Sender,
        clock: SimClock,
        period_s: float = 2.0,
        window: int = 8,
    ) -> None:
        self.store = store
        self.sender = sender
        self.clock = clock
        self.period_s = period_s
        self.window = window
        self._samples: dict[VehicleId, deque[tuple[float, float]]] = {}
        self._task: asyncio.Task | None = None
        self.replies = 0
        self.stale = 0
        ingest.tap("TIMESYNC", self._on_timesync)

    def request(self, vid: VehicleId) -> bool:
        """One TIMESYNC request (tc1 = 0, ts1 = our time in ns)."""
        ts1 = int(self.clock.now_s() * 1e9)
        return self.sender.send(vid, mav.MAVLink_timesync_message(0, ts1))

    def _on_timesync(self, vid: VehicleId, msg: MAVLinkMessage) -> None:
        if msg.tc1 == 0:
            return  # a request from the vehicle's side; we do not serve time
        now = self.clock.now_s()
        ts1 = msg.ts1 / 1e9
        rtt = now - ts1
        if not 0.0 <= rtt < 60.0:
            self.stale += 1
            return
        offset = ts1 + rtt / 2.0 - msg.tc1 / 1e9
        samples = self._samples.setdefault(vid, deque(maxlen=self.window))
        samples.append((rtt, offset))
        best_rtt, best_offset = min(samples)
        rec = self.store.record(vid)
        if rec is not None:
            rec.clock_offset_s = best_offset
            rec.extra["timesync_rtt_s"] = best_rtt
            rec.extra["clock_synced"] = 1.0
        self.replies += 1

    def forget(self, vid: VehicleId) -> None:
        """Drop samples (after a reboot the vehicle clock restarted)."""
        self._samples.pop(vid, None)

    def start(self) -> None:
        """Start the periodic requests."""
        if self._task is None:
            self._task = asyncio.get_running_loop().create_task(self._run(), name="timesync")

    async def stop(self) -> None:
        """Stop the periodic requests."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._task
            self._task = None

    async def _run(self) -> None:
        while True:
            for vid, rec in list(self.store.records.items()):
                if rec.link_state == LinkState.CONNECTED:
                    self.request(vid)
            await self.clock.sleep(self.period_s)

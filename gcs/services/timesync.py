"""Clock offsets between the control center and each vehicle, by MAVLink TIMESYNC.

Plans are stamped in vehicle time and statuses arrive in vehicle time, so delay compensation
needs offset = control-center time - vehicle time. Ingest seeds it with the minimum of
(receipt time - message time), which carries the smallest uplink delay in it; TIMESYNC
round trips remove that bias when the two directions are delayed alike: offset =
(ts1 + rtt/2) - tc1.

The offset need not be constant: a simulator that cannot keep its time scale on a loaded
machine runs its clock slower than ours, and real clocks drift. So the estimate is a line
fitted to the recent samples (offset against our time, weighted towards short round trips)
and evaluated now, not a single best sample that may be many seconds stale.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from gcs.clock import SimClock
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState
from gcs.link.codec import Received
from gcs.link.dialect import swarmgcs as mav
from gcs.services.background import BackgroundLoop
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
        period_s: float = 1.0,
        window: int = 6,
    ) -> None:
        self.store = store
        self.sender = sender
        self.clock = clock
        self.period_s = period_s
        self.window = window
        # per vehicle: (our time of the sample, rtt, offset)
        self._samples: dict[VehicleId, deque[tuple[float, float, float]]] = {}
        self._fit: dict[VehicleId, tuple[float, float, float]] = {}  # (t_ref, offset, slope)
        self._loop = BackgroundLoop("timesync", self._run)
        self.replies = 0
        self.stale = 0
        ingest.tap("TIMESYNC", self._on_timesync)

    def request(self, vid: VehicleId) -> bool:
        """One TIMESYNC request (tc1 = 0, ts1 = our time in ns)."""
        ts1 = int(self.clock.now_s() * 1e9)
        return self.sender.send(vid, mav.MAVLink_timesync_message(0, ts1))

    def _on_timesync(self, vid: VehicleId, msg: Received) -> None:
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
        samples.append((ts1 + rtt / 2.0, rtt, offset))
        self._fit[vid] = fit_offset(samples)
        rec = self.store.record(vid)
        if rec is not None:
            t_ref, off, slope = self._fit[vid]
            rec.clock_offset_s = off + slope * (now - t_ref)
            rec.extra["timesync_rtt_s"] = min(s[1] for s in samples)
            rec.extra["clock_drift"] = slope
            rec.extra["clock_synced"] = 1.0
        self.replies += 1

    def offset_at(self, vid: VehicleId, t_s: float) -> float | None:
        """Estimated offset (our time - vehicle time) at our time t_s."""
        fit = self._fit.get(vid)
        if fit is None:
            rec = self.store.record(vid)
            return None if rec is None else rec.clock_offset_s
        t_ref, off, slope = fit
        return off + slope * (t_s - t_ref)

    def forget(self, vid: VehicleId) -> None:
        """Drop samples (after a reboot the vehicle clock restarted)."""
        self._samples.pop(vid, None)
        self._fit.pop(vid, None)

    def start(self) -> None:
        """Start the periodic requests."""
        self._loop.start()

    async def stop(self) -> None:
        """Stop the periodic requests."""
        await self._loop.stop()

    async def _run(self) -> None:
        while True:
            for vid, rec in list(self.store.records.items()):
                if rec.link_state == LinkState.CONNECTED:
                    self.request(vid)
            await self.clock.sleep(self.period_s)


def fit_offset(samples: deque[tuple[float, float, float]]) -> tuple[float, float, float]:
    """(t_ref, offset at t_ref, slope) from (t, rtt, offset) samples.

    Weighted least squares, weight 1/(rtt + 1 ms)^2 (a short round trip bounds the error of
    its sample), through the newest sample's time; one sample gives slope 0.
    """
    arr = np.asarray(samples, dtype=float)
    t, rtt, off = arr[:, 0], arr[:, 1], arr[:, 2]
    t_ref = float(t[-1])
    if len(arr) < 3 or float(t.max() - t.min()) < 1e-6:
        k = int(np.argmin(rtt))
        return t_ref, float(off[k]), 0.0
    w = 1.0 / (rtt + 1e-3) ** 2
    x = t - t_ref
    sw, sx, sy = w.sum(), (w * x).sum(), (w * off).sum()
    sxx, sxy = (w * x * x).sum(), (w * x * off).sum()
    den = sw * sxx - sx * sx
    if abs(den) < 1e-12:
        return t_ref, float(sy / sw), 0.0
    slope = (sw * sxy - sx * sy) / den
    intercept = (sy - slope * sx) / sw
    return t_ref, float(intercept), float(slope)

"""Track recorder: every vehicle's position sampled at a fixed rate into bounded histories."""

from __future__ import annotations

from collections import deque

from gcs.clock import SimClock
from gcs.domain.ids import VehicleId
from gcs.services.background import BackgroundLoop
from gcs.services.fleet_store import FleetStore

TrackPoint = tuple[float, float, float, float]  # (t_s, north_m, east_m, down_m)


class TrackRecorder:
    """Samples the fleet store (simulated time); keeps at most max_points per vehicle."""

    def __init__(
        self, store: FleetStore, clock: SimClock, rate_hz: float = 1.0, max_points: int = 20_000
    ) -> None:
        self.store = store
        self.clock = clock
        self.period_s = 1.0 / rate_hz
        self.max_points = max_points
        self.tracks: dict[VehicleId, deque[TrackPoint]] = {}
        self._loop = BackgroundLoop("tracks", self._run)

    def sample(self) -> None:
        """Record one point per vehicle with a position."""
        now = self.clock.now_s()
        for vid, rec in self.store.records.items():
            if rec.pos_ned_m is None:
                continue
            track = self.tracks.get(vid)
            if track is None:
                track = self.tracks[vid] = deque(maxlen=self.max_points)
            n, e, d = rec.pos_ned_m
            track.append((now, n, e, d))

    def since(self, t_s: float = -1e18) -> dict[VehicleId, list[TrackPoint]]:
        """Points at or after t_s, per vehicle."""
        return {vid: [p for p in tr if p[0] >= t_s] for vid, tr in self.tracks.items()}

    def start(self) -> None:
        """Start sampling."""
        self._loop.start()

    async def stop(self) -> None:
        """Stop sampling."""
        await self._loop.stop()

    async def _run(self) -> None:
        next_t = self.clock.now_s()
        while True:
            self.sample()
            next_t += self.period_s
            await self.clock.sleep_until(next_t)

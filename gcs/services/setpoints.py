"""Setpoint streams: the newest setpoint per vehicle, re-sent at a steady rate.

PX4 leaves offboard mode when setpoints stop for 0.5 s, so a planner that decides once per
control period must not be the only sender: each stream re-sends its latest message at
`rate_hz` (>= 2 Hz, simulated time) until replaced or cleared. Messages are built by a
factory at send time so timestamps are fresh.
"""

from __future__ import annotations

from collections.abc import Callable

from gcs.clock import SimClock
from gcs.domain.ids import VehicleId
from gcs.link.codec import MAVLinkMessage
from gcs.services.background import BackgroundLoop
from gcs.services.commander import Sender

MessageFactory = Callable[[], MAVLinkMessage]


class SetpointStreams:
    """Per-vehicle latest-setpoint streams driven by one task."""

    def __init__(self, sender: Sender, clock: SimClock, rate_hz: float = 10.0) -> None:
        if rate_hz < 2.0:
            raise ValueError(f"setpoint rate_hz must be >= 2 (PX4 offboard timeout), got {rate_hz}")
        self.sender = sender
        self.clock = clock
        self.rate_hz = rate_hz
        self._streams: dict[VehicleId, MessageFactory] = {}
        self._loop = BackgroundLoop("setpoints", self._run)
        self.sent = 0

    def set(self, vid: VehicleId, factory: MessageFactory, send_now: bool = True) -> None:
        """Replace a vehicle's setpoint (sent at once, then at the stream rate)."""
        self._streams[vid] = factory
        if send_now and self.sender.send(vid, factory()):
            self.sent += 1

    def clear(self, vid: VehicleId | None = None) -> None:
        """Stop one stream, or all."""
        if vid is None:
            self._streams.clear()
        else:
            self._streams.pop(vid, None)

    def active(self) -> list[VehicleId]:
        """Vehicles with a stream."""
        return list(self._streams)

    def start(self) -> None:
        """Start the resend loop."""
        self._loop.start()

    async def stop(self) -> None:
        """Stop the resend loop."""
        await self._loop.stop()

    async def _run(self) -> None:
        period = 1.0 / self.rate_hz
        next_t = self.clock.now_s()
        while True:
            next_t += period
            await self.clock.sleep_until(next_t)
            for vid, factory in list(self._streams.items()):
                if self.sender.send(vid, factory()):
                    self.sent += 1
            now = self.clock.now_s()
            if now - next_t > 5 * period:  # fell far behind (suspended?): don't burst
                next_t = now

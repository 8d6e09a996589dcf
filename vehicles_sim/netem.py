"""Emulated network impairments on the GCS link (6.2.5: tau_gc, tau_cg, tau_ca), in simulated time.

Each vehicle has one `Netem` per direction, built from `scenario.network.impairment(direction)`:
rover->center "gc", center->rover "cg", center->UAV "ca", UAV->center "ac". A datagram is
dropped with probability `loss`, otherwise delayed by `delay_s` (fixed) or uniform in
[0, delay_s] (random; reordering is then possible, as on a real network). Seeded per vehicle and
direction so runs repeat. The runner owns the release queue; the API port is never impaired.
"""

from __future__ import annotations

import heapq
import itertools
import random
from dataclasses import dataclass, field
from typing import Any

from gcs.config.network import LinkImpairment

UPLINK_DIRECTION = {"ugv": "cg", "uav": "ca"}  # control center -> vehicle
DOWNLINK_DIRECTION = {"ugv": "gc", "uav": "ac"}  # vehicle -> control center


class Netem:
    """Loss and delay decisions for one direction of one vehicle's GCS link."""

    def __init__(self, impairment: LinkImpairment, seed: str) -> None:
        self.delay_s = float(impairment.delay_s)
        self.random_delay = impairment.delay_mode == "random"
        self.loss = float(impairment.loss)
        self.active = self.delay_s > 0.0 or self.loss > 0.0
        self.rng = random.Random(seed)
        self.passed = 0
        self.dropped = 0

    def decide(self) -> float | None:
        """Delay in simulated seconds for the next datagram, or None when it is lost."""
        if self.loss > 0.0 and self.rng.random() < self.loss:
            self.dropped += 1
            return None
        self.passed += 1
        if self.random_delay:
            return self.rng.uniform(0.0, self.delay_s)
        return self.delay_s


@dataclass(order=True)
class _Pending:
    release_s: float
    order: int
    deliver: Any = field(compare=False)
    payload: bytes = field(compare=False)
    addr: tuple = field(compare=False)


class DelayQueue:
    """Datagrams held until their release time (simulated seconds), FIFO among equal times."""

    def __init__(self) -> None:
        self._heap: list[_Pending] = []
        self._count = itertools.count()

    def __len__(self) -> int:
        return len(self._heap)

    def push(self, release_s: float, deliver: Any, payload: bytes, addr: tuple) -> None:
        """Hold `payload` for `deliver(payload, addr)` at `release_s`."""
        heapq.heappush(self._heap, _Pending(release_s, next(self._count), deliver, payload, addr))

    def next_release_s(self) -> float | None:
        """Earliest release time held."""
        return self._heap[0].release_s if self._heap else None

    def release(self, t_s: float) -> int:
        """Deliver everything due at t_s; returns how many."""
        n = 0
        while self._heap and self._heap[0].release_s <= t_s:
            item = heapq.heappop(self._heap)
            item.deliver(item.payload, item.addr)
            n += 1
        return n

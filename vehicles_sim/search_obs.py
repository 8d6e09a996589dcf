"""Search-world integration: each airborne UAV observes the ground at the sensor rate and reports
what it saw as SWARM_SEARCH_OBS (split into parts of 60 cells), as chapter 6.3's UAVs do.

The world (targets, threats, sensor model) is `vehicles_sim.world.World`, ground truth that only
the simulator reads. Threat-zone violations are counted per UAV for the metrics.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from gcs.config.world import WorldConfig
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.uav import UavFleet

CELLS_PER_PART = 60
log = logging.getLogger(__name__)


def obs_messages(
    seq: int, t_s: float, pos_ne_m: tuple[float, float], cells: np.ndarray, detected: np.ndarray
) -> list[Any]:
    """The SWARM_SEARCH_OBS parts for one observation (at least one, even if no cells)."""
    cells = np.asarray(cells, dtype=np.int64).ravel()
    detected = np.asarray(detected, dtype=bool).ravel()
    parts = max(1, math.ceil(cells.size / CELLS_PER_PART))
    out = []
    for k in range(parts):
        c = cells[k * CELLS_PER_PART : (k + 1) * CELLS_PER_PART]
        d = detected[k * CELLS_PER_PART : (k + 1) * CELLS_PER_PART]
        cell_field = np.zeros(CELLS_PER_PART, dtype=np.int64)
        cell_field[: c.size] = c
        bits = np.packbits(np.pad(d, (0, CELLS_PER_PART + 4 - d.size)), bitorder="little")[:8]
        out.append(
            mavlink.MAVLink_swarm_search_obs_message(
                int(t_s * 1e6),
                seq & 0xFFFFFFFF,
                float(pos_ne_m[0]),
                float(pos_ne_m[1]),
                k,
                parts,
                int(c.size),
                [int(v) for v in cell_field],
                [int(b) for b in bits],
            )
        )
    return out


class Radio(Protocol):
    """How a UAV's observations leave: its endpoint, to every telemetry destination."""

    def pack(self, msg: Any) -> bytes:
        """Frame one message as this vehicle."""
        ...

    def broadcast(self, data: bytes) -> None:
        """Send to every telemetry destination."""
        ...


class SearchObserver:
    """Steps the world and emits every airborne UAV's observations at `sensor.rate_hz`."""

    def __init__(
        self, fleet: UavFleet, radios: Sequence[Radio], world: Any, rate_hz: float
    ) -> None:
        self.fleet = fleet
        self.radios = radios
        self.world = world
        self.period_s = 1.0 / rate_hz
        self.next_s = 0.0
        n = fleet.n
        self.seq = np.zeros(n, dtype=np.int64)
        self.violations = np.zeros(n, dtype=np.int64)
        self.observations = 0

    @classmethod
    def for_scenario(
        cls, config: WorldConfig, fleet: UavFleet, radios: Sequence[Radio], seed: int
    ) -> SearchObserver | None:
        """None (with a warning) if the world module is not available."""
        try:
            from vehicles_sim.world import World
        except ImportError as exc:
            log.warning("search world unavailable (%s): no SWARM_SEARCH_OBS", exc)
            return None
        return cls(fleet, radios, World(config, seed), config.sensor.rate_hz)

    def step(self, t_s: float) -> None:
        """Observe if the sensor period has elapsed."""
        if t_s + 1e-9 < self.next_s:
            return
        self.next_s += self.period_s
        if self.next_s <= t_s:
            self.next_s = t_s + self.period_s
        fleet = self.fleet
        self.world.step(t_s)
        pos = fleet.position_ned_m()
        airborne = np.flatnonzero(~fleet.on_ground)
        for i in airborne.tolist():
            p = pos[i].copy()
            if self.world.is_violation(p):
                self.violations[i] += 1
            cells, detected = self.world.observe(p, t_s)
            radio = self.radios[i]
            for msg in obs_messages(int(self.seq[i]), t_s, (p[0], p[1]), cells, detected):
                radio.broadcast(radio.pack(msg))
            self.seq[i] += 1
            self.observations += 1

"""The simulated search world: targets, threat zones and the UAVs' downward sensors.

Ground truth. The control center never reads it; the sim sends each observation as
SWARM_SEARCH_OBS, and only metrics and dashboards read target_positions_ne_m().

Sensor: the cells whose centre is within footprint_diameter_m / 2 of the UAV (any altitude)
are observed; each reports a detection with p_detect if a target is in it, else with
p_false_alarm (the bad-weather values inside bad-weather zones). Every look is an independent
draw from the world's own random stream, so a run is reproducible for a seed and call order.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.world import WorldConfig
from vehicles_sim.world.targets import TargetSet

Array = NDArray[np.float64]


class World:
    """Targets moving in the area, threat zones, and per-cell detection draws."""

    def __init__(self, world_cfg: WorldConfig, seed: int) -> None:
        self.cfg = world_cfg
        self.area = world_cfg.area
        target_seed, sensor_seed = np.random.SeedSequence(seed).spawn(2)
        self.targets = TargetSet(
            world_cfg.targets, self.area, world_cfg.threats, np.random.default_rng(target_seed)
        )
        self._sensor_rng = np.random.default_rng(sensor_seed)
        self.p_detect, self.p_false_alarm = world_cfg.sensor.cell_rates(
            self.area, world_cfg.threats
        )
        self._radius_m = world_cfg.sensor.radius_m
        self._forbidding = [z for z in world_cfg.threats if z.kind != "bad_weather"]
        self._boxes = [
            (np.min(z.polygon_ne_m, axis=0), np.max(z.polygon_ne_m, axis=0))
            for z in self._forbidding
        ]

    @property
    def time_s(self) -> float:
        """Simulated time the targets are at."""
        return self.targets.time_s

    @property
    def target_ids(self) -> list[str]:
        """Target ids in the order of target_positions_ne_m()."""
        return list(self.targets.ids)

    def step(self, t_s: float) -> None:
        """Advance the targets to simulated time t_s."""
        self.targets.step(float(t_s))

    def observe(
        self, pos_ned_m: ArrayLike, t_s: float
    ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """One sensor look from a UAV at pos_ned_m: observed cells (row-major) and reports.

        Targets are first advanced to t_s if it is later than the world's time.
        """
        pos = np.asarray(pos_ned_m, dtype=float).reshape(-1)
        if pos.size < 2 or not np.all(np.isfinite(pos[:2])):
            raise ValueError(f"pos_ned_m: expected finite (north, east[, down]), got {pos_ned_m!r}")
        self.step(t_s)
        cells = self.area.disc_cells(pos[:2], self._radius_m)
        if len(cells) == 0:
            return cells, np.zeros(0, dtype=bool)
        occupied = np.zeros(len(cells), dtype=bool)
        tc = self.targets.cells()
        for c in tc[tc >= 0]:
            occupied |= cells == c
        rate = np.where(occupied, self.p_detect[cells], self.p_false_alarm[cells])
        detected = self._sensor_rng.random(len(cells)) < rate
        return cells, detected

    def observe_many(
        self, pos_ned_m: ArrayLike, t_s: float
    ) -> list[tuple[NDArray[np.int64], NDArray[np.bool_]]]:
        """observe() for several UAVs at one time, in row order (same draws as one by one)."""
        pos = np.asarray(pos_ned_m, dtype=float).reshape(-1, 3)
        if not np.all(np.isfinite(pos[:, :2])):
            raise ValueError(f"pos_ned_m: expected finite positions, got {pos.tolist()}")
        self.step(t_s)
        looks = [self.area.disc_cells(p[:2], self._radius_m) for p in pos]
        tc = self.targets.cells()
        tc = tc[tc >= 0]
        draws = self._sensor_rng.random(sum(len(c) for c in looks))
        out = []
        k = 0
        for cells in looks:
            occupied = np.zeros(len(cells), dtype=bool)
            for c in tc:
                occupied |= cells == c
            rate = np.where(occupied, self.p_detect[cells], self.p_false_alarm[cells])
            out.append((cells, draws[k : k + len(cells)] < rate))
            k += len(cells)
        return out

    def is_violation(self, pos_ned_m: ArrayLike) -> bool:
        """Whether a vehicle at pos_ned_m is inside a zone forbidden at its altitude."""
        pos = np.asarray(pos_ned_m, dtype=float).reshape(-1)
        if pos.size == 2:
            pos = np.append(pos, 0.0)
        return bool(self.violations(pos[None, :3])[0])

    def violations(self, pos_ned_m: ArrayLike) -> NDArray[np.bool_]:
        """is_violation for (n, 3) NED positions at once (altitude = -down)."""
        pos = np.asarray(pos_ned_m, dtype=float).reshape(-1, 3)
        out = np.zeros(len(pos), dtype=bool)
        for zone, (lo, hi) in zip(self._forbidding, self._boxes, strict=True):
            near = np.all((pos[:, :2] >= lo) & (pos[:, :2] <= hi), axis=1)
            if np.any(near):
                out[near] |= zone.forbids(pos[near, :2], -pos[near, 2])
        return out

    def target_positions_ne_m(self) -> Array:
        """(n, 2) true target positions (metrics and dashboards only)."""
        return self.targets.pos_ne_m.copy()

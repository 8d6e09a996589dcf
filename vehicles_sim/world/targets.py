"""Ground-truth target motion (6.36): static, deterministic, random tours; vectorized.

x_t(k+1) = x_t(k) + dx with dx = v_t t_s for deterministic motion and, for random tours, legs
on a heading uniform on [0, 2 pi) lasting an exponential time (mean mean_leg_s). Targets
reflect at the area edge and bounce off zones closed to ground vehicles (mountains, no-fly
zones: our choice, so every target stays visible to a UAV that respects the zones).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gcs.config.world import AreaConfig, TargetConfig, ThreatZone

Array = NDArray[np.float64]

_MAX_SUBSTEP_S = 5.0


class TargetSet:
    """Positions and motion state of every target; advanced in simulated time."""

    def __init__(
        self,
        targets: list[TargetConfig],
        area: AreaConfig,
        threats: list[ThreatZone],
        rng: np.random.Generator,
    ) -> None:
        self.ids = [t.id for t in targets]
        self.area = area
        self.rng = rng
        self.blockers = [z for z in threats if z.kind in ("no_fly", "mountain")]
        self._boxes = [
            (np.min(z.polygon_ne_m, axis=0), np.max(z.polygon_ne_m, axis=0)) for z in self.blockers
        ]
        self.pos_ne_m = np.array([t.pos_ne_m for t in targets], dtype=float).reshape(-1, 2)
        self.speed_m_s = np.array([t.speed_m_s for t in targets], dtype=float)
        self.motion = np.array([t.motion for t in targets], dtype=object)
        self.mean_leg_s = np.array([t.mean_leg_s for t in targets], dtype=float)
        self.random = self.motion == "random_tour"
        self.moving = (self.motion != "static") & (self.speed_m_s > 0.0)
        heading = np.radians([t.heading_deg for t in targets]).astype(float)
        n_rand = int(np.count_nonzero(self.random))
        heading[self.random] = rng.uniform(0.0, 2.0 * np.pi, n_rand)
        self.heading_rad = heading
        self.leg_left_s = np.where(self.random, rng.exponential(1.0, len(targets)), np.inf)
        self.leg_left_s[self.random] *= self.mean_leg_s[self.random]
        self.time_s = 0.0

    def _blocked(self, pos: Array) -> NDArray[np.bool_]:
        out = np.zeros(len(pos), dtype=bool)
        for zone, (lo, hi) in zip(self.blockers, self._boxes, strict=True):
            near = np.all((pos >= lo) & (pos <= hi), axis=1)
            if np.any(near):
                out[near] |= zone.contains(pos[near])
        return out

    def step(self, t_s: float) -> None:
        """Advance to simulated time t_s (earlier times are ignored: truth never rewinds)."""
        dt_total = t_s - self.time_s
        if dt_total <= 0.0:
            return
        self.time_s = t_s
        if not np.any(self.moving):
            return
        n_sub = int(np.ceil(dt_total / _MAX_SUBSTEP_S))
        dt = dt_total / n_sub
        size = np.asarray(self.area.size_ned_m)
        mv = self.moving
        for _ in range(n_sub):
            self.leg_left_s[self.random] -= dt
            ended = self.random & (self.leg_left_s <= 0.0)
            if np.any(ended):
                k = int(np.count_nonzero(ended))
                self.heading_rad[ended] = self.rng.uniform(0.0, 2.0 * np.pi, k)
                self.leg_left_s[ended] = self.rng.exponential(1.0, k) * self.mean_leg_s[ended]
            vel = self.speed_m_s[:, None] * np.stack(
                [np.cos(self.heading_rad), np.sin(self.heading_rad)], -1
            )
            new = self.pos_ne_m + np.where(mv[:, None], vel * dt, 0.0)
            for axis in (0, 1):
                low = new[:, axis] < 0.0
                high = new[:, axis] >= size[axis]
                new[low, axis] = -new[low, axis]
                new[high, axis] = 2.0 * size[axis] - new[high, axis] - 1e-6
                vel[low | high, axis] *= -1.0
            self.heading_rad = np.where(mv, np.arctan2(vel[:, 1], vel[:, 0]), self.heading_rad)
            blocked = mv & self._blocked(new)
            if np.any(blocked):
                new[blocked] = self.pos_ne_m[blocked]
                self.heading_rad[blocked] += np.pi
            self.pos_ne_m = new

    def cells(self) -> NDArray[np.int64]:
        """Flat cell of each target."""
        return self.area.cell_of(self.pos_ne_m)

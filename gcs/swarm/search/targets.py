"""Belief over one prior target's position: a particle filter under the 6.36 motion models.

The chapter's search map (6.37) has one probability per cell and no update rule. For a target
the scenario describes (Table 6.2: known position, known initial position and speed, known
velocity) a cell-independent Bernoulli map is the wrong model: searching half of a blob without
a detection should raise the probability of the other half, and a moving target's probability
should travel and spread. A particle filter does both exactly, for static targets, deterministic
motion and random tours alike, and stays cheap (a few hundred particles per target).

The likelihood of one look is written relative to "every observed cell is empty": a particle in
an observed cell c is weighted by Pd/Pf (report) or (1-Pd)/(1-Pf) (no report); all others by 1.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from gcs.config.search import PriorBlob
from gcs.config.world import AreaConfig

Array = NDArray[np.float64]

_MAX_SUBSTEP_S = 30.0
_PF_FLOOR = 1e-9


class TargetBelief:
    """Weighted particles for one prior target plus the mass of "it is not there"."""

    def __init__(
        self,
        blob: PriorBlob,
        area: AreaConfig,
        ground_blocked: NDArray[np.bool_],
        n_particles: int,
        rng: np.random.Generator,
    ) -> None:
        self.blob = blob
        self.label = blob.id or f"prior@{blob.center_ne_m[0]:.0f},{blob.center_ne_m[1]:.0f}"
        self._area = area
        self._blocked = ground_blocked
        self._rng = rng
        self.resolved = False
        self.time_s = blob.t0_s
        self.pos_ne_m = self._draw_positions(n_particles)
        if blob.motion == "deterministic":
            assert blob.heading_deg is not None
            self.heading_rad = np.full(n_particles, np.radians(blob.heading_deg))
            self.heading_rad += rng.normal(0.0, np.radians(2.0), n_particles)
        else:
            self.heading_rad = rng.uniform(0.0, 2.0 * np.pi, n_particles)
        self.leg_left_s = rng.exponential(blob.mean_leg_s, n_particles)
        self.speed_m_s = np.full(n_particles, blob.speed_m_s)
        if blob.motion != "static":
            self.speed_m_s *= 1.0 + rng.normal(0.0, 0.05, n_particles)
        self.weight = np.full(n_particles, blob.weight / n_particles)
        self.absent = 1.0 - blob.weight
        self._cells = area.cell_of(self.pos_ne_m)
        self._box = self._bbox()

    def _bbox(self) -> tuple[float, float, float, float]:
        """Particle extent (north min, north max, east min, east max)."""
        p = self.pos_ne_m
        return (
            float(p[:, 0].min()),
            float(p[:, 0].max()),
            float(p[:, 1].min()),
            float(p[:, 1].max()),
        )

    def may_see(self, center_ne_m: Array, radius_m: float) -> bool:
        """Whether a look of radius_m at center_ne_m can touch any particle's cell."""
        n0, n1, e0, e1 = self._box
        r = radius_m + self._area.cell_size_m
        return not (
            center_ne_m[0] + r < n0
            or center_ne_m[0] - r > n1
            or center_ne_m[1] + r < e0
            or center_ne_m[1] - r > e1
        )

    # -- motion ---------------------------------------------------------------------------
    def _free(self, pos: Array) -> NDArray[np.bool_]:
        cells = self._area.cell_of(pos)
        ok = cells >= 0
        ok[ok] = ~self._blocked[cells[ok]]
        return ok

    def _draw_positions(self, n: int) -> Array:
        out = np.empty((n, 2))
        todo = np.arange(n)
        for _ in range(50):
            cand = self._rng.normal(self.blob.center_ne_m, self.blob.sigma_m, (len(todo), 2))
            ok = self._free(cand)
            out[todo[ok]] = cand[ok]
            todo = todo[~ok]
            if len(todo) == 0:
                return out
        # a blob mostly outside the free area: clamp the rest into the area
        size = np.asarray(self._area.size_ned_m)
        out[todo] = np.clip(
            self._rng.normal(self.blob.center_ne_m, self.blob.sigma_m, (len(todo), 2)),
            0.0,
            size - 1e-6,
        )
        return out

    def predict(self, to_s: float) -> None:
        """Advance the particles to time to_s (no-op for static targets or past times)."""
        dt_total = to_s - self.time_s
        if dt_total <= 0.0:
            return
        self.time_s = to_s
        if self.blob.motion == "static" or self.blob.speed_m_s <= 0.0:
            return
        n_sub = int(np.ceil(dt_total / _MAX_SUBSTEP_S))
        dt = dt_total / n_sub
        size = np.asarray(self._area.size_ned_m)
        cells = self._cells  # of the current positions, kept in step with them
        for _ in range(n_sub):
            if self.blob.motion == "random_tour":
                self.leg_left_s -= dt
                ended = self.leg_left_s <= 0.0
                if np.any(ended):
                    k = int(np.count_nonzero(ended))
                    self.heading_rad[ended] = self._rng.uniform(0.0, 2.0 * np.pi, k)
                    self.leg_left_s[ended] = self._rng.exponential(self.blob.mean_leg_s, k)
            step = self.speed_m_s * dt
            new = np.empty_like(self.pos_ne_m)
            new[:, 0] = self.pos_ne_m[:, 0] + step * np.cos(self.heading_rad)
            new[:, 1] = self.pos_ne_m[:, 1] + step * np.sin(self.heading_rad)
            # reflect at the area edge (the world's targets do the same)
            for axis in (0, 1):
                low = new[:, axis] < 0.0
                high = new[:, axis] >= size[axis]
                flip = low | high
                if flip.any():
                    new[low, axis] = -new[low, axis]
                    new[high, axis] = 2.0 * size[axis] - new[high, axis] - 1e-6
                    vec = np.stack([np.cos(self.heading_rad), np.sin(self.heading_rad)], -1)
                    vec[flip, axis] *= -1.0
                    self.heading_rad = np.arctan2(vec[:, 1], vec[:, 0])
            new_cells = self._area.cell_of(new)
            blocked = new_cells < 0
            blocked[~blocked] = self._blocked[new_cells[~blocked]]
            new[blocked] = self.pos_ne_m[blocked]
            self.heading_rad[blocked] += np.pi
            self.pos_ne_m = new
            cells = np.where(blocked, cells, new_cells)
        self._cells = cells
        self._box = self._bbox()

    # -- observation ----------------------------------------------------------------------
    def cells(self) -> NDArray[np.int64]:
        """Flat cell of each particle (-1 outside the area), cached between motions."""
        return self._cells

    def update(self, lr_by_cell: Array) -> None:
        """Bayes update with per-cell likelihood ratios (1 where nothing was observed)."""
        cells = self.cells()
        lr = np.where(cells >= 0, lr_by_cell[np.maximum(cells, 0)], 1.0)
        self.weight *= lr
        total = float(self.weight.sum()) + self.absent
        if total <= 0.0 or not np.isfinite(total):
            # every hypothesis was ruled out (cannot happen with Pf > 0): restart from the prior
            self.weight[:] = self.blob.weight / len(self.weight)
            self.absent = 1.0 - self.blob.weight
            return
        self.weight /= total
        self.absent /= total

    def mass_in_area(self) -> float:
        """Probability that the target is in the area (not 'absent')."""
        return float(self.weight.sum())

    def cell_mass(self, n_cells: int) -> Array:
        """Probability that the target is in each cell (flat)."""
        cells = self.cells()
        ok = cells >= 0
        out = np.bincount(cells[ok], weights=self.weight[ok], minlength=n_cells)
        return out.astype(float, copy=False)

    def prior_distance(self, pos_ne_m: Array, t_s: float) -> float:
        """How many prior spreads pos is from where the prior alone puts the target at t_s.

        The prior predictive, not the particles: a moving target's particles can all be
        ruled out near the truth by misses (sample impoverishment), so a real detection of it
        may find no particle mass nearby. Spread: sigma, plus the distance a random tour can
        cover (speed x elapsed time), plus 5 % of a deterministic track's length.
        """
        b = self.blob
        dt = max(0.0, t_s - b.t0_s)
        centre = np.asarray(b.center_ne_m, dtype=float)
        spread = b.sigma_m
        if b.motion == "deterministic" and b.heading_deg is not None:
            h = math.radians(b.heading_deg)
            centre = centre + b.speed_m_s * dt * np.array([math.cos(h), math.sin(h)])
            spread += 0.05 * b.speed_m_s * dt
        elif b.motion == "random_tour":
            spread += b.speed_m_s * dt
        return float(np.linalg.norm(np.asarray(pos_ne_m, dtype=float)[:2] - centre) / spread)

    def mass_near(self, pos_ne_m: Array, radius_m: float) -> float:
        """Probability mass within radius_m of a point."""
        d2 = np.sum((self.pos_ne_m - pos_ne_m) ** 2, axis=1)
        return float(self.weight[d2 <= radius_m * radius_m].sum())

    def resample_if_degenerate(self, jitter_m: float) -> bool:
        """Systematic resampling when the effective sample size drops below a third."""
        w = self.weight
        s = float(w.sum())
        if s <= 0.0:
            return False
        ess = s * s / float(np.sum(w * w))
        n = len(w)
        if ess >= n / 3.0:
            return False
        u = (self._rng.random() + np.arange(n)) / n
        idx = np.minimum(np.searchsorted(np.cumsum(w / s), u), n - 1)
        pos = self.pos_ne_m[idx] + self._rng.normal(0.0, jitter_m, (n, 2))
        keep_old = ~self._free(pos)
        pos[keep_old] = self.pos_ne_m[idx][keep_old]
        self.pos_ne_m = pos
        self.heading_rad = self.heading_rad[idx].copy()
        self.leg_left_s = self.leg_left_s[idx].copy()
        self.speed_m_s = self.speed_m_s[idx].copy()
        self.weight = np.full(n, s / n)
        self._cells = self._area.cell_of(self.pos_ne_m)
        self._box = self._bbox()
        return True


def look_likelihood_ratio(
    detected: NDArray[np.bool_], p_detect: Array, p_false_alarm: Array
) -> Array:
    """Likelihood ratio of one look at each observed cell, relative to 'that cell is empty'.

    Pd/Pf for a report, (1-Pd)/(1-Pf) for silence; Pf is floored so a perfect sensor stays
    finite.
    """
    pf = np.maximum(p_false_alarm, _PF_FLOOR)
    return np.where(detected, p_detect / pf, (1.0 - p_detect) / np.maximum(1.0 - pf, _PF_FLOOR))

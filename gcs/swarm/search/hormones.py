"""Digital hormones of the extended search map (6.39, 6.40).

Each UAV deposits an activator Gaussian (a_A, sigma) and a negative inhibitor Gaussian
(a_I, rho) centred where it is; the field keeps a fraction tau_H per decision period (6.40).
Positions and widths are in cell units, as in 6.39 where (a, b) and (x, y) are grid coordinates;
cell (i, j)'s centre is at (i + 0.5, j + 0.5).

The chapter's 6.40 steps once per decision ("t + 1"); UAVs here deposit every
deposit_period_s with strength deposit_period_s / decision_period_s, and retention is
tau_H ** (dt / decision_period_s), the same field for any deposit rate.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.search import HormoneConfig
from gcs.config.world import AreaConfig

Array = NDArray[np.float64]

_TRUNCATE_RHO = 3.5


def hormone_increment(cfg: HormoneConfig, dist2_cells: ArrayLike) -> Array:
    """Delta H_A + Delta H_I of 6.39 at squared distances (cells^2) from the depositor."""
    r2 = np.asarray(dist2_cells, dtype=float)
    s2 = cfg.sigma_cells**2
    p2 = cfg.rho_cells**2
    act = cfg.a_activator / (2.0 * math.pi * s2) * np.exp(-r2 / (2.0 * s2))
    inh = cfg.a_inhibitor / (2.0 * math.pi * p2) * np.exp(-r2 / (2.0 * p2))
    return act - inh


class HormoneField:
    """The H layer: deposited where the UAVs are, dissipating with tau_H."""

    def __init__(self, cfg: HormoneConfig, area: AreaConfig, decision_period_s: float) -> None:
        self.cfg = cfg
        self.area = area
        self.decision_period_s = decision_period_s
        self.field = np.zeros((area.cells_x, area.cells_y))
        self._reach = math.ceil(_TRUNCATE_RHO * cfg.rho_cells)

    def dissipate(self, dt_s: float) -> None:
        """H <- tau_H^(dt / period) H (6.40's first term)."""
        if dt_s > 0.0:
            self.field *= self.cfg.tau_h ** (dt_s / self.decision_period_s)

    def deposit(self, pos_ne_m: ArrayLike, strength: float = 1.0) -> None:
        """Add strength * (Delta H_A + Delta H_I) around each (north, east) position (6.40)."""
        pts = np.asarray(pos_ne_m, dtype=float).reshape(-1, 2)
        cs = self.area.cell_size_m
        for north, east in pts:
            if not (math.isfinite(north) and math.isfinite(east)):
                continue
            a, b = north / cs, east / cs
            i0 = max(0, math.floor(a) - self._reach)
            i1 = min(self.area.cells_x, math.floor(a) + self._reach + 1)
            j0 = max(0, math.floor(b) - self._reach)
            j1 = min(self.area.cells_y, math.floor(b) + self._reach + 1)
            if i1 <= i0 or j1 <= j0:
                continue
            di = np.arange(i0, i1) + 0.5 - a
            dj = np.arange(j0, j1) + 0.5 - b
            d2 = di[:, None] ** 2 + dj[None, :] ** 2
            self.field[i0:i1, j0:j1] += strength * hormone_increment(self.cfg, d2)

    def flat(self) -> Array:
        """The field as a flat row-major array (a view)."""
        return self.field.reshape(-1)

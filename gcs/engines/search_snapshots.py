"""Copies of the control center's search maps at chosen mission times (figure 6.16).

The direct search engine asks at every sample; a snapshot holds p (target probability),
chi (certainty) and the digital hormone H as (cells_x, cells_y) grids, rounded so a 2-hour
run with a handful of snapshots stays a few MB of results.json.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray


class _Maps(Protocol):
    def probability(self) -> NDArray[np.float64]: ...
    def certainty(self) -> NDArray[np.float64]: ...
    def hormone_map(self) -> NDArray[np.float64]: ...


class MapSnapshots:
    """Takes one snapshot per requested time, at the first sample at or after it."""

    def __init__(self, times_s: Sequence[float]) -> None:
        times = sorted(float(t) for t in times_s)
        if any(t < 0.0 for t in times):
            raise ValueError(f"snapshot times must be >= 0, got {times}")
        self.pending = times
        self.taken: list[dict[str, Any]] = []

    def maybe_take(self, t_s: float, maps: _Maps) -> None:
        """Snapshot the maps if a requested time has come (several due at once: one copy)."""
        due = [t for t in self.pending if t <= t_s + 1e-9]
        if not due:
            return
        self.pending = [t for t in self.pending if t > t_s + 1e-9]
        snap = {
            "t_s": float(t_s),
            "requested_s": due,
            "p": np.round(maps.probability(), 6).tolist(),
            "chi": np.round(maps.certainty(), 4).tolist(),
            "hormone": np.round(maps.hormone_map(), 4).tolist(),
        }
        self.taken.append(snap)

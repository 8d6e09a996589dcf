"""Search-map snapshots: one per requested time, at the first sample at or after it."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.engines.search_snapshots import MapSnapshots


class _Maps:
    def __init__(self) -> None:
        self.k = 0.0

    def probability(self) -> np.ndarray:
        return np.full((2, 3), self.k)

    def certainty(self) -> np.ndarray:
        return np.full((2, 3), 0.5)

    def hormone_map(self) -> np.ndarray:
        return np.full((2, 3), -self.k)


def test_snapshots_are_taken_once_at_the_first_sample_due() -> None:
    snaps = MapSnapshots([25.0, 0.0, 20.0, 100.0])
    maps = _Maps()
    for t in (0.0, 10.0, 20.0, 30.0, 40.0):
        maps.k = t
        snaps.maybe_take(t, maps)
    assert [s["t_s"] for s in snaps.taken] == [0.0, 20.0, 30.0]
    assert snaps.taken[2]["requested_s"] == [25.0]
    assert snaps.taken[1]["p"] == [[20.0] * 3] * 2 and snaps.taken[1]["hormone"][0][0] == -20.0
    assert snaps.pending == [100.0]  # past the end: never taken, never invented
    with pytest.raises(ValueError, match=">= 0"):
        MapSnapshots([-1.0])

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


def test_ragged_track_samples_become_nan_padded_arrays() -> None:
    from gcs.engines.figures import _rectangular

    out = _rectangular([[[0.0, 1.0], [2.0, 3.0]], [[4.0, 5.0]]], 2)
    assert out.shape == (2, 2, 2)
    assert out[1, 0].tolist() == [4.0, 5.0] and np.isnan(out[1, 1]).all()
    assert _rectangular([], 3).shape == (0, 0, 3)

"""Coverage value and value-to-go (gcs.swarm.search.value): hand-computed answers."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.world import AreaConfig
from gcs.swarm.search.value import coverage_value

AREA = AreaConfig(cells_x=3, cells_y=4, cell_size_m=500.0)


def test_coverage_value_counts_done_neighbours_and_the_outside() -> None:
    observed = np.zeros(AREA.n_cells, dtype=bool)
    observed[[0, 5]] = True  # cells (0, 0) and (1, 1)
    searchable = np.ones(AREA.n_cells, dtype=bool)
    searchable[11] = False  # cell (2, 3): a zone
    v = coverage_value(observed, searchable, AREA, w_edge=0.5).reshape(3, 4)
    assert v[0, 0] == 0.0 and v[1, 1] == 0.0 and v[2, 3] == 0.0  # done cells are worth nothing
    # (0, 1): 3 outside + (0, 0) + (1, 1) done = 5 of 8
    assert v[0, 1] == pytest.approx(1.0 + 0.5 * 5 / 8)
    # (1, 2): neighbours (0,1) (0,2) (0,3) (1,1) (1,3) (2,1) (2,2) (2,3): (1,1), (2,3) done
    assert v[1, 2] == pytest.approx(1.0 + 0.5 * 2 / 8)
    # (2, 2): 3 outside + (1, 1) + (2, 3) = 5 of 8
    assert v[2, 2] == pytest.approx(1.0 + 0.5 * 5 / 8)
    # a corner with nothing done next to it: its 5 outside neighbours
    assert v[2, 0] == pytest.approx(1.0 + 0.5 * 6 / 8)  # plus (1, 1)

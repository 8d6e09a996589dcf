"""Search world integration: airborne UAVs report their sensor footprint as SWARM_SEARCH_OBS."""

from __future__ import annotations

import time

import numpy as np

from gcs.config import load_scenario
from tests.contract.conftest import RawGcs


def test_uavs_send_search_observations_of_their_footprint(gcs: RawGcs, sim) -> None:
    sc = load_scenario("search")
    r = sim(sc, time_scale=20.0)
    assert r.search is not None
    since = time.monotonic()
    time.sleep(1.0)  # ~20 simulated seconds at 1 Hz per UAV
    obs = gcs.received("SWARM_SEARCH_OBS", since=since)
    by_uav: dict[int, list] = {}
    for m in obs:
        by_uav.setdefault(m.get_srcSystem(), []).append(m)
    assert set(by_uav) == {1, 2, 3, 4}
    area = sc.world.area
    radius = sc.world.sensor.footprint_diameter_m / 2
    for msgs in by_uav.values():
        seqs = [m.seq for m in msgs]
        assert len(seqs) >= 10 and seqs == sorted(seqs)
        stamps = np.array([m.time_usec for m in msgs]) / 1e6
        assert np.allclose(np.diff(stamps), 1.0 / sc.world.sensor.rate_hz, atol=0.06)
        for m in msgs:
            assert m.parts == 1 and m.part == 0 and 0 < m.count <= 60
            cells = np.array(m.cells[: m.count])
            i, j = cells // area.cells_y, cells % area.cells_y
            centre_n = (i + 0.5) * area.cell_size_m
            centre_e = (j + 0.5) * area.cell_size_m
            d = np.hypot(centre_n - m.pos_n, centre_e - m.pos_e)
            assert np.all(d <= radius + area.cell_size_m)  # every cell under the footprint
            bits = np.unpackbits(np.array(m.detected, dtype=np.uint8), bitorder="little")
            assert not bits[m.count :].any()  # no detection bits past the valid cells
    assert r.search.observations >= 40
    assert r.search.violations.sum() == 0

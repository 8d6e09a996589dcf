"""Ground-truth world (vehicles_sim.world): grid, footprints, zones, targets, sensor."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.world import (
    AreaConfig,
    SensorConfig,
    TargetConfig,
    ThreatZone,
    WorldConfig,
    points_in_polygon,
)
from vehicles_sim.world import World

AREA = AreaConfig(cells_x=20, cells_y=30, cell_size_m=500.0)


def test_cell_index_is_row_major_north_rows() -> None:
    assert AREA.cell_of([[0.0, 0.0]])[0] == 0
    assert AREA.cell_of([[499.9, 1000.1]])[0] == 2  # row 0, column 2
    assert AREA.cell_of([[500.0, 0.0]])[0] == 30  # row 1 starts after cells_y cells
    assert AREA.cell_of([[-1.0, 10.0], [10.0, 15000.0], [np.nan, 1.0]]).tolist() == [-1, -1, -1]
    centers = AREA.cell_centers_ne_m([0, 31])
    assert centers.tolist() == [[250.0, 250.0], [750.0, 750.0]]


@pytest.mark.parametrize("seed", range(5))
def test_disc_cells_are_exactly_the_centres_within_the_radius(seed: int) -> None:
    rng = np.random.default_rng(seed)
    centers = AREA.cell_centers_ne_m()
    for _ in range(20):
        p = rng.uniform([-800, -800], [AREA.size_ned_m[0] + 800, AREA.size_ned_m[1] + 800])
        got = set(AREA.disc_cells(p, 1000.0).tolist())
        want = set(np.flatnonzero(np.hypot(*(centers - p).T) <= 1000.0).tolist())
        assert got == want


def test_footprint_at_a_cell_centre_has_13_cells() -> None:
    assert len(AREA.disc_cells(AREA.cell_centers_ne_m([5 * 30 + 5])[0], 1000.0)) == 13


def test_polygon_containment_convex_and_concave() -> None:
    square = [(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)]
    pts = np.array([[5.0, 5.0], [11.0, 5.0], [-0.1, 3.0], [9.9, 0.1]])
    assert points_in_polygon(pts, square).tolist() == [True, False, False, True]
    u_shape = [(0, 0), (0, 10), (10, 10), (10, 7), (3, 7), (3, 3), (10, 3), (10, 0)]
    pts = np.array([[5.0, 5.0], [1.0, 5.0], [5.0, 1.0], [5.0, 8.5]])
    assert points_in_polygon(pts, u_shape).tolist() == [False, True, True, True]


def _zone(kind: str, height: float = 0.0) -> ThreatZone:
    poly = [(1000.0, 1000.0), (1000.0, 3000.0), (3000.0, 3000.0), (3000.0, 1000.0)]
    return ThreatZone(id=kind, kind=kind, polygon_ne_m=poly, height_m=height)


def test_zone_effects() -> None:
    inside = np.array([[2000.0, 2000.0]])
    outside = np.array([[4000.0, 2000.0]])
    assert _zone("no_fly").forbids(inside, 5000.0)[0]
    assert not _zone("no_fly").forbids(outside, 0.0)[0]
    mountain = _zone("mountain", 1800.0)
    assert mountain.forbids(inside, 1000.0)[0]
    assert not mountain.forbids(inside, 2000.0)[0]
    assert not _zone("bad_weather").forbids(inside, 0.0)[0]
    with pytest.raises(ValueError, match="height_m"):
        _zone("mountain", 0.0)


def test_world_is_violation_uses_altitude() -> None:
    cfg = WorldConfig(area=AREA, threats=[_zone("mountain", 1500.0), _zone("bad_weather")])
    world = World(cfg, 0)
    assert world.is_violation([2000.0, 2000.0, -1000.0])
    assert not world.is_violation([2000.0, 2000.0, -1600.0])
    assert not world.is_violation([5000.0, 2000.0, -1000.0])
    assert world.violations(np.array([[2000, 2000, -10.0], [5000, 5000, -10.0]])).tolist() == [
        True,
        False,
    ]


def test_static_and_deterministic_targets_follow_6_36() -> None:
    targets = [
        TargetConfig(id="s", pos_ne_m=(2000.0, 2000.0)),
        TargetConfig(
            id="d", pos_ne_m=(1000.0, 1000.0), motion="deterministic", speed_m_s=2.0, heading_deg=90
        ),
    ]
    world = World(WorldConfig(area=AREA, targets=targets), 3)
    world.step(1000.0)
    pos = world.target_positions_ne_m()
    assert pos[0].tolist() == [2000.0, 2000.0]
    assert pos[1] == pytest.approx([1000.0, 3000.0], abs=1e-6)


def test_deterministic_target_reflects_at_the_edge() -> None:
    # east edge at 15 km: start 1 km before it at 10 m/s -> after 300 s, 2 km back inside
    t = TargetConfig(
        id="d", pos_ne_m=(5000.0, 14000.0), motion="deterministic", speed_m_s=10.0, heading_deg=90
    )
    world = World(WorldConfig(area=AREA, targets=[t]), 0)
    world.step(300.0)
    assert world.target_positions_ne_m()[0] == pytest.approx([5000.0, 13000.0], abs=1e-3)


def test_random_tours_move_at_their_speed_with_uniform_headings_and_exp_legs() -> None:
    n = 400
    targets = [
        TargetConfig(
            id=f"r{k}",
            pos_ne_m=(5000.0, 7500.0),
            motion="random_tour",
            speed_m_s=1.0,
            mean_leg_s=100.0,
        )
        for k in range(n)
    ]
    big = AreaConfig(cells_x=400, cells_y=400, cell_size_m=500.0)
    world = World(WorldConfig(area=big, targets=targets), 11)
    start = world.target_positions_ne_m()
    headings0 = world.targets.heading_rad.copy()
    # headings uniform on [0, 2pi): mean resultant length ~ 1/sqrt(n)
    assert abs(np.mean(np.exp(1j * headings0))) < 4.0 / math.sqrt(n)
    legs = world.targets.leg_left_s.copy()
    assert np.mean(legs) == pytest.approx(100.0, rel=0.15)
    assert np.std(legs) == pytest.approx(100.0, rel=0.2)  # exponential: std = mean
    world.step(50.0)
    moved = np.hypot(*(world.target_positions_ne_m() - start).T)
    assert np.all(moved <= 50.0 + 1e-6)
    # legs that did not end in 50 s moved exactly v t in a straight line
    straight = legs > 50.0
    assert moved[straight] == pytest.approx(50.0, abs=1e-6)


def test_targets_stay_in_the_area_and_out_of_closed_zones() -> None:
    zone = ThreatZone(
        id="F",
        kind="no_fly",
        polygon_ne_m=[(3000.0, 5000.0), (3000.0, 9000.0), (7000.0, 9000.0), (7000.0, 5000.0)],
    )
    targets = [
        TargetConfig(
            id=f"r{k}",
            pos_ne_m=(1000.0 + 400 * k, 2000.0),
            motion="random_tour",
            speed_m_s=20.0,
            mean_leg_s=60.0,
        )
        for k in range(20)
    ]
    world = World(WorldConfig(area=AREA, threats=[zone], targets=targets), 5)
    size = np.array(AREA.size_ned_m)
    for t in np.arange(10.0, 3000.0, 10.0):
        world.step(t)
        pos = world.target_positions_ne_m()
        assert np.all(pos >= 0.0) and np.all(pos < size)
        assert not np.any(zone.contains(pos))


def test_sensor_rates_match_pd_and_pf_including_bad_weather() -> None:
    bw = ThreatZone(
        id="B",
        kind="bad_weather",
        polygon_ne_m=[(5000.0, 0.0), (5000.0, 15000.0), (10000.0, 15000.0), (10000.0, 0.0)],
    )
    sensor = SensorConfig(p_detect=0.9, p_false_alarm=0.05, bad_weather_p_detect=0.5)
    targets = [
        TargetConfig(id="a", pos_ne_m=(1250.0, 1250.0)),
        TargetConfig(id="b", pos_ne_m=(7250.0, 1250.0)),
    ]
    world = World(WorldConfig(area=AREA, threats=[bw], targets=targets, sensor=sensor), 2)
    hits = {0: 0, 1: 0}
    false, empty_looks = 0, 0
    looks = 2000
    for k in range(looks):
        for idx, (n, e) in enumerate([(1250.0, 1250.0), (7250.0, 1250.0)]):
            cells, det = world.observe([n, e, -1000.0], float(k))
            tcell = AREA.cell_of([[n, e]])[0]
            hits[idx] += int(det[cells == tcell][0])
            if idx == 0:
                false += int(det[cells != tcell].sum())
                empty_looks += int(np.count_nonzero(cells != tcell))
    for idx, pd in ((0, 0.9), (1, 0.5)):
        sd = math.sqrt(pd * (1 - pd) / looks)
        assert abs(hits[idx] / looks - pd) < 5 * sd
    pf_hat = false / empty_looks
    assert abs(pf_hat - 0.05) < 5 * math.sqrt(0.05 * 0.95 / empty_looks)


def test_world_is_deterministic_for_a_seed() -> None:
    cfg = WorldConfig(
        area=AREA,
        targets=[TargetConfig(id="r", pos_ne_m=(5000, 5000), motion="random_tour", speed_m_s=3)],
    )

    def run(seed: int) -> list[list[int]]:
        w = World(cfg, seed)
        out = []
        for k in range(50):
            cells, det = w.observe([5000.0 + 10 * k, 5000.0, -500.0], float(k * 10))
            out.append([*cells[det].tolist(), round(float(w.target_positions_ne_m()[0, 0]), 6)])
        return out

    assert run(7) == run(7)
    assert run(7) != run(8)


def test_observe_rejects_bad_positions() -> None:
    world = World(WorldConfig(area=AREA), 0)
    with pytest.raises(ValueError, match="pos_ned_m"):
        world.observe([np.nan, 0.0, 0.0], 0.0)
    cells, det = world.observe([-50000.0, 0.0, -100.0], 0.0)
    assert len(cells) == 0 and len(det) == 0

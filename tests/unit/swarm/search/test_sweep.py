"""Sweep routes (lawnmower lanes, Dubins joins, prior-first lane order) and route bookkeeping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.world import AreaConfig
from gcs.swarm.search.sweep import (
    join_route,
    lane_strips,
    lawnmower_route,
    next_undone,
    route_footprints,
    strip_lanes,
    strip_route,
    tracking_seed,
)

AREA = AreaConfig(cells_x=100, cells_y=100, cell_size_m=500.0)
CORNERS = np.array([[1000.0, 1000.0], [1000.0, 49000.0], [49000.0, 1000.0], [49000.0, 49000.0]])


def test_whole_lanes_split_evenly_and_strips_go_to_the_nearest_uavs() -> None:
    owner, strips = lane_strips(AREA, CORNERS, 2000.0)
    widths = sorted(round((b - a) / 2000.0) for a, b in strips)
    assert widths == [6, 6, 6, 7]  # 25 lanes of 2 km over 50 km
    assert sorted(strips) == [
        (0.0, 14000.0),
        (14000.0, 26000.0),
        (26000.0, 38000.0),
        (38000.0, 50000.0),
    ]
    # UAVs at east 0 take the two western strips, those at east 50 km the eastern ones
    west = {strips[0], strips[2]}
    assert west == {(0.0, 14000.0), (14000.0, 26000.0)}
    assert set(np.unique(owner)) == {0, 1, 2, 3}


def test_lanes_are_one_footprint_apart_and_the_route_flies_them_all() -> None:
    lanes = strip_lanes(0.0, 14000.0, 2000.0)
    assert lanes.tolist() == [1000.0 + 2000.0 * k for k in range(7)]
    route = strip_route(AREA, (0.0, 14000.0), (1000.0, 1000.0, math.radians(45)), 2000.0, 2000.0)
    # every lane is flown edge to edge (north-south straight at its east offset)
    for e in lanes:
        on = np.abs(route.points_ne_m[:, 1] - e) < 1.0
        north = route.points_ne_m[on, 0]
        assert north.min() <= 0.0 and north.max() >= 50000.0
    # turns at R_min: half circles (4 km offsets) mostly, one 2 km loop: ~25 km of turns
    lane_len = 7 * 51000.0
    assert lane_len < route.length_m < lane_len + 7 * 2 * math.pi * 2000.0


def test_prior_mass_puts_its_lane_first() -> None:
    lanes = np.array([1000.0, 3000.0, 5000.0, 7000.0])
    mass = np.array([0.0, 0.0, 0.0, 1.0])
    north = np.array([0.0, 0.0, 0.0, 25000.0])
    plain = lawnmower_route((0.0, 0.0, 0.0), lanes, 0.0, 50000.0, 2000.0)
    first = lawnmower_route((0.0, 0.0, 0.0), lanes, 0.0, 50000.0, 2000.0, mass, north, 1.0)

    def arrival(route) -> float:  # type: ignore[no-untyped-def]
        hit = np.flatnonzero(np.hypot(*(route.points_ne_m - [25000.0, 7000.0]).T) < 200.0)
        return float(route.s_m[hit[0]])

    assert arrival(first) < arrival(plain)
    assert arrival(first) < 45000.0  # Dubins onto the far lane, then half of it


def test_next_undone_skips_observed_route_points() -> None:
    route = strip_route(AREA, (0.0, 14000.0), (1000.0, 1000.0, 0.0), 2000.0, 2000.0)
    s, cells = route_footprints(route, AREA, 1000.0)
    done = np.zeros(AREA.n_cells, dtype=bool)
    assert next_undone(s, cells, done, 0.0) == 0.0
    seen = np.unique(cells[s <= 20000.0])
    done[seen[seen >= 0]] = True
    nxt = next_undone(s, cells, done, 0.0)
    assert nxt is not None and nxt > 20000.0 - 1e-6
    done[:] = True
    assert next_undone(s, cells, done, 0.0) is None


def test_join_route_starts_at_the_pose_and_keeps_the_route() -> None:
    route = strip_route(AREA, (0.0, 14000.0), (1000.0, 1000.0, 0.0), 2000.0, 2000.0)
    joined = join_route((30000.0, 20000.0, 1.0), route.tail(60000.0), 2000.0)
    assert joined.points_ne_m[0] == pytest.approx([30000.0, 20000.0])
    assert joined.points_ne_m[-1] == pytest.approx(route.points_ne_m[-1])


def test_tracking_seed_converges_onto_a_lane_without_overshoot() -> None:
    route = lawnmower_route((0.0, 1000.0, 0.0), np.array([1000.0]), 0.0, 50000.0, 2000.0)
    # 400 m east of the lane, heading along it: the rollout closes in monotonically
    refs, u = tracking_seed(route, 5000.0, np.array([5000.0, 1400.0]), 0.0, 2000.0, 5, 1.0)
    offset = refs[:, 1] - 1000.0
    assert np.all(np.abs(u) <= 1.0)
    assert abs(offset[-1]) < 150.0
    assert np.all(offset > -50.0)  # never swings far past the lane


def test_scalar_route_lookups_match_the_vectorized_ones() -> None:
    # at1/project1 are tracking_seed's plain-float copies of at/project: same arithmetic
    route = strip_route(AREA, (0.0, 14000.0), (1000.0, 1000.0, math.radians(45)), 2000.0, 2000.0)
    rng = np.random.default_rng(2)
    for s in rng.uniform(-500.0, route.length_m + 500.0, 200):
        pos, psi = route.at(np.array([s]))
        assert route.at1(float(s)) == (float(pos[0, 0]), float(pos[0, 1]), float(psi[0]))
    points, arcs = rng.uniform(0, 20000, (100, 2)), rng.uniform(0, route.length_m, 100)
    for p, s in zip(points, arcs, strict=True):
        lo, hi = s - 700.0, s + 1400.0
        assert route.project1(float(p[0]), float(p[1]), lo, hi) == route.project(p, lo, hi)


@pytest.mark.parametrize("seed", range(4))
def test_compiled_rollout_equals_the_interpreted_code(seed: int) -> None:
    from gcs.swarm.search.tracking import rollout

    rng = np.random.default_rng(seed)
    route = strip_route(AREA, (0.0, 14000.0), (1000.0, 1000.0, 0.3), 2000.0, 2000.0)
    sm, pn, pe, hd = route.arrays
    for _ in range(10):
        s0 = float(rng.uniform(0.0, route.length_m))
        pos, _ = route.at(np.array([s0]))
        n0, e0 = (pos[0] + rng.normal(0.0, 800.0, 2)).tolist()
        args = (sm, pn, pe, hd, s0, n0, e0, float(rng.uniform(-3, 3)), 2000.0, 5, 1.0, 4, 2000.0)
        fast, slow = rollout(*args), rollout.py_func(*args)
        assert np.array_equal(fast[0], slow[0]) and np.array_equal(fast[1], slow[1])


def test_route_etas_are_distance_along_the_route_over_speed() -> None:
    from gcs.swarm.search.guidance import SearchGuidance
    from gcs.swarm.search.sweep import Route, route_footprints

    guid = SearchGuidance.__new__(SearchGuidance)
    guid.area, guid.diameter_m = AREA, 2000.0
    # one UAV on a straight northbound lane at east 5 km, 10 km along it
    n = np.arange(0.0, 40001.0, 100.0)
    route = Route(np.stack([n, np.full_like(n, 5000.0)], -1), np.zeros_like(n), n.copy())
    from gcs.swarm.search.guidance import _Uav

    u = _Uav()
    u.route, u.cursor_m = route, 10000.0
    u.route_s, u.route_cells = route_footprints(route, AREA, 1000.0)
    u.route_pts = route.at(u.route_s)[0]
    guid.uavs = [u]
    # reach = footprint radius + one cell = 1500 m: a point at north 30 km, 1 km off the lane,
    # is within reach from north 30 - 1.118 km on, so first at the 500 m sample at 29 km:
    # 19 km ahead of the cursor at 100 m/s
    pts = np.array([[30000.0, 6000.0], [30000.0, 9000.0], [5000.0, 5000.0]])
    etas = guid._route_etas_s(pts, 100.0)
    assert etas[0] == pytest.approx(190.0)
    assert np.isinf(etas[1])  # never within reach
    assert np.isinf(etas[2])  # behind the cursor

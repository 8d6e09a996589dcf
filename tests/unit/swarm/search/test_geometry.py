"""Search geometry: turn-limited arcs, Dubins paths, footprint stencils, forbidden rasters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.world import AreaConfig, ThreatZone
from gcs.swarm.search.dubins import dubins_path
from gcs.swarm.search.geometry import (
    ForbiddenRaster,
    SwathStencil,
    arc_track,
    escape_circles,
    vertex_disc_stencil,
)
from gcs.swarm.search.objective import UnionScratch, union_sum

R_MIN = 2000.0
AREA = AreaConfig(cells_x=40, cells_y=40, cell_size_m=500.0)


def _circumradius(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    ab = np.linalg.norm(b - a, axis=-1)
    bc = np.linalg.norm(c - b, axis=-1)
    ca = np.linalg.norm(a - c, axis=-1)
    cross = np.abs((b - a)[..., 0] * (c - a)[..., 1] - (b - a)[..., 1] * (c - a)[..., 0])
    with np.errstate(divide="ignore"):
        return np.where(cross > 1e-9, ab * bc * ca / (2.0 * cross), np.inf)


def test_straight_and_full_circle_known_answers() -> None:
    tr = arc_track([[0.0, 0.0]], [math.pi / 2], np.zeros((1, 3)), 1000.0, 4)
    assert tr.points_ne_m[0, -1] == pytest.approx([0.0, 3000.0], abs=1e-9)
    # 2 pi R of arcs at curvature 1/R end where they started, heading unchanged mod 2 pi
    n = 8
    step = 2 * math.pi * R_MIN / n
    tr = arc_track([[100.0, -50.0]], [0.3], np.full((1, n), step / R_MIN), step, 3)
    assert tr.points_ne_m[0, -1] == pytest.approx([100.0, -50.0], abs=1e-6)
    assert math.remainder(tr.headings_rad[0, -1] - 0.3, 2 * math.pi) == pytest.approx(0, abs=1e-9)
    # every sample of that turn lies on the circle of radius R through the start
    centre = np.array([100.0, -50.0]) + R_MIN * np.array(
        [math.cos(0.3 + math.pi / 2), math.sin(0.3 + math.pi / 2)]
    )
    r = np.linalg.norm(tr.samples_ne_m[0] - centre, axis=1)
    assert r == pytest.approx(R_MIN, rel=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_turn_limited_tracks_never_turn_tighter_than_r_min(seed: int) -> None:
    rng = np.random.default_rng(seed)
    step = 2000.0
    dmax = step / R_MIN
    u = rng.uniform(-1.0, 1.0, (200, 5))
    psi0 = rng.uniform(-3, 3, 200)
    tr = arc_track(rng.uniform(0, 1e4, (200, 2)), psi0, u * dmax, step, 8)
    s = tr.samples_ne_m
    radius = _circumradius(s[:, :-2], s[:, 1:-1], s[:, 2:])
    # three points on one arc give its radius; across a step boundary the curvature changes,
    # but a path built from arcs of radius >= R_min can never bend tighter than R_min
    assert radius.min() >= R_MIN * (1 - 1e-6)
    assert np.all(
        np.abs(np.diff(np.concatenate([psi0[:, None], tr.headings_rad], 1))) <= dmax + 1e-12
    )


def test_dubins_reaches_the_goal_with_known_lengths() -> None:
    rng = np.random.default_rng(0)
    for _ in range(300):
        s = (*rng.uniform(-8e3, 8e3, 2), rng.uniform(-math.pi, math.pi))
        g = (*rng.uniform(-8e3, 8e3, 2), rng.uniform(-math.pi, math.pi))
        path = dubins_path(s, g, R_MIN)
        pts, hdg = path.sample(50.0)
        assert pts[-1] == pytest.approx(g[:2], abs=1e-3)
        assert math.remainder(hdg[-1] - g[2], 2 * math.pi) == pytest.approx(0, abs=1e-6)
        assert path.length_m >= math.hypot(g[0] - s[0], g[1] - s[1]) - 1e-6
        assert _circumradius(pts[:-2], pts[1:-1], pts[2:]).min() >= R_MIN * (1 - 1e-6)
    # known answers: straight ahead; a U-turn onto a lane 2R away is one half circle
    assert dubins_path((0, 0, 0), (5000, 0, 0), R_MIN).length_m == pytest.approx(5000.0)
    u_turn = dubins_path((0, 0, 0), (0, 2 * R_MIN, math.pi), R_MIN)
    assert u_turn.length_m == pytest.approx(math.pi * R_MIN)


def test_vertex_stencil_gives_a_two_km_swath() -> None:
    sten = vertex_disc_stencil(1000.0, 500.0)
    assert len(sten) == 12
    assert sorted({int(j) for j in sten[:, 1]}) == [-2, -1, 0, 1]  # 4 columns = 2 km


@pytest.mark.parametrize("seed", range(3))
def test_swath_stencil_lists_exactly_the_union_of_footprints(seed: int) -> None:
    rng = np.random.default_rng(seed)
    sw = SwathStencil.build(1000.0, 500.0)
    tr = arc_track(
        rng.uniform(2e3, 1.8e4, (30, 2)),
        rng.uniform(-3, 3, 30),
        rng.uniform(-1, 1, (30, 5)),
        2000.0,
        4,
    )
    cells, ok = sw.path_cells(tr.samples_ne_m, AREA)
    full = vertex_disc_stencil(1000.0, 500.0)
    for b in range(30):
        vi = np.floor(tr.samples_ne_m[b, :, 0] / 500 + 0.5).astype(int)
        vj = np.floor(tr.samples_ne_m[b, :, 1] / 500 + 0.5).astype(int)
        ii = (vi[:, None] + full[:, 0]).ravel()
        jj = (vj[:, None] + full[:, 1]).ravel()
        inside = (ii >= 0) & (ii < 40) & (jj >= 0) & (jj < 40)
        want = set((ii[inside] * 40 + jj[inside]).tolist())
        assert set(cells[b][ok[b]].tolist()) == want


def test_union_sum_counts_each_key_once_per_row() -> None:
    rng = np.random.default_rng(1)
    keys = rng.integers(0, 50, (7, 40))
    values = rng.random(50)
    scratch = UnionScratch()
    got = union_sum(keys, values[keys], 50, scratch)
    want = [values[np.unique(k)].sum() for k in keys]
    assert got == pytest.approx(want)
    # the scratch's cached indices serve other shapes too, and a reused table stays exact
    for b, m in ((3, 40), (7, 11), (7, 40)):
        keys = rng.integers(0, 50, (b, m))
        want = [values[np.unique(k)].sum() for k in keys]
        assert union_sum(keys, values[keys], 50, scratch) == pytest.approx(want)


def test_forbidden_raster_blocks_the_grown_zone_and_outside_the_box() -> None:
    zone = ThreatZone(
        id="F",
        kind="no_fly",
        polygon_ne_m=[(5000.0, 5000.0), (5000.0, 9000.0), (9000.0, 9000.0), (9000.0, 5000.0)],
    )
    mountain = ThreatZone(
        id="M",
        kind="mountain",
        height_m=500.0,
        polygon_ne_m=[(12000.0, 12000.0), (12000.0, 14000.0), (14000.0, 14000.0), (14000, 12000)],
    )
    ras = ForbiddenRaster.build(AREA, [zone, mountain], 1000.0, 300.0, 2000.0, res_m=100.0)
    assert ras.lookup(np.array([[7000.0, 7000.0], [5000.0 - 250.0, 7000.0]])).all()
    assert not ras.lookup(np.array([[5000.0 - 500.0, 7000.0]]))[0]
    # the mountain is below the flight altitude: open
    assert not ras.lookup(np.array([[13000.0, 13000.0]]))[0]
    assert ras.lookup(np.array([[-2100.0, 100.0], [100.0, 22100.0]])).all()
    assert not ras.lookup(np.array([[-1900.0, 100.0]]))[0]


def test_escape_circles_pass_through_the_pose_at_radius_r() -> None:
    pts = escape_circles(np.array([[1000.0, 2000.0]]), np.array([0.0]), R_MIN)[0]
    right, left = pts[:12], pts[12:]
    assert right[-1] == pytest.approx([1000.0, 2000.0], abs=1e-9)
    assert np.linalg.norm(right - [1000.0, 2000.0 + R_MIN], axis=1) == pytest.approx(R_MIN)
    assert np.linalg.norm(left - [1000.0, 2000.0 - R_MIN], axis=1) == pytest.approx(R_MIN)


def test_swath_delta_rows_list_each_new_cell_once_then_padding() -> None:
    st = SwathStencil.build(1000.0, 500.0)
    disc = {tuple(o) for o in st.full.tolist()}
    for m in range(9):
        di, dj = m // 3 - 1, m % 3 - 1
        moved = {(a + di, b + dj) for a, b in disc}
        want = {(a - di, b - dj) for a, b in moved - disc}  # relative to the new vertex
        real = [tuple(o) for o in st.delta[m, : st.delta_len[m]].tolist()]
        assert len(real) == len(set(real)) and set(real) == want
    assert st.delta_len[4] == 0  # no move gains no cell

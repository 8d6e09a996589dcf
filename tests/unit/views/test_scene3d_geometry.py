"""Pure geometry of the 3D view: frames, quaternions, meshes (volumes), trails, scales."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.views.geometry import (
    dart_mesh,
    heading_quaternions,
    marker_size_m,
    mesh_volume,
    ned_to_scene,
    polygon_area,
    prism_mesh,
    rotate_by_quaternion,
    scene_scale_m,
    trail_segments,
    triangulate_polygon,
    wedge_mesh,
)


def test_ned_to_scene_is_enu_scaled() -> None:
    p = ned_to_scene([[100.0, 200.0, -50.0]], 10.0)
    assert p.tolist() == [[20.0, 10.0, 5.0]]  # x east, y north, z up


@pytest.mark.parametrize(
    ("heading", "direction"),
    [(0.0, (0, 1, 0)), (90.0, (1, 0, 0)), (180.0, (0, -1, 0)), (270.0, (-1, 0, 0)),
     (45.0, (2**-0.5, 2**-0.5, 0))],
)  # fmt: skip
def test_heading_quaternion_turns_plus_x_to_the_heading(heading, direction) -> None:
    q = heading_quaternions([heading])
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(rotate_by_quaternion(q, [[1.0, 0.0, 0.0]]), [direction], atol=1e-12)


def test_triangulation_covers_the_polygon_area() -> None:
    square = [(0, 0), (2, 0), (2, 2), (0, 2)]
    concave = [(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)]  # an arrow-head: one reflex corner
    for poly in (square, concave, concave[::-1]):
        p = np.asarray(poly, dtype=float)
        tris = triangulate_polygon(p)
        assert tris.shape == (len(p) - 2, 3)
        areas = [polygon_area(p[t]) for t in tris]
        assert all(a > 0 for a in areas)  # counter-clockwise, none degenerate
        assert sum(areas) == pytest.approx(abs(polygon_area(p)))
    # the reflex vertex of the arrow-head is never inside an ear: centroids lie inside
    p = np.asarray(concave, dtype=float)
    from gcs.config.world import points_in_polygon

    cents = np.array([p[t].mean(axis=0) for t in triangulate_polygon(p)])
    assert points_in_polygon(cents, p).all()


def test_prism_is_closed_and_outward() -> None:
    hexagon = [(np.cos(a), np.sin(a)) for a in np.linspace(0, 2 * np.pi, 7)[:-1]]
    for poly in (hexagon, hexagon[::-1]):
        v, f = prism_mesh(poly, 1.0, 4.0)
        area = abs(polygon_area(np.asarray(poly)))
        assert mesh_volume(v, f) == pytest.approx(area * 3.0)  # > 0: outward-facing
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        _, counts = np.unique(edges, axis=0, return_counts=True)
        assert (counts == 2).all()  # watertight: every edge shared by two triangles
    v, f = wedge_mesh()
    assert mesh_volume(v, f) > 0 and v[:, 0].argmax() == 0  # nose along +x
    v, f = dart_mesh()
    assert v[f].shape[1:] == (3, 3) and v[:, 0].max() == 1.0


def test_trail_segments() -> None:
    a = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=float)
    b = np.array([[5, 5, 5]], dtype=float)  # too short for a segment
    c = np.array([[0, 1, 0], [0, 2, 0]], dtype=float)
    segs, owner = trail_segments([a, b, c])
    assert segs.shape == (3, 2, 3) and owner.tolist() == [0, 0, 2]
    assert segs[1].tolist() == [[1, 0, 0], [2, 0, 0]]
    empty, own = trail_segments([])
    assert empty.shape == (0, 2, 3) and own.size == 0


def test_scene_scale_and_marker_size() -> None:
    assert scene_scale_m(50_000.0) == 500.0
    assert scene_scale_m(5_000.0) == 50.0
    assert scene_scale_m(12_000.0) == 200.0
    assert scene_scale_m(None) == 50.0 and scene_scale_m(float("nan")) == 50.0
    pts = np.array([[0.0, 0.0], [300.0, 400.0]])
    assert marker_size_m(pts, 0.1, 1.0, 1000.0) == pytest.approx(50.0)
    assert marker_size_m(pts[:1], 0.1, 7.0, 1000.0) == 7.0
    assert marker_size_m(pts, 10.0, 1.0, 100.0) == 100.0

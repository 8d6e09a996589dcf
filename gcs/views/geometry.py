"""Pure numpy geometry for the 3D view: frames, orientations, marker meshes, threat prisms, trails.

Scene frame: x = east, y = north, z = up (ENU), in scene units of `metres_per_unit` metres
(three.js clips beyond its camera's far plane, so a 50 km search area is shown at 500 m/unit).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

F = NDArray[np.float64]


def scene_scale_m(extent_m: float | None, target_units: float = 100.0) -> float:
    """Metres per scene unit so the scene spans about target_units (a round 1-2-5 value)."""
    if extent_m is None or not math.isfinite(extent_m) or extent_m <= 0:
        return 50.0
    raw = extent_m / target_units
    exp = math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10**exp >= raw:
            return m * 10**exp
    return 10.0 ** (exp + 1)


def ned_to_scene(pos_ned_m: ArrayLike, metres_per_unit: float) -> F:
    """(..., 3) NED metres -> (..., 3) ENU scene units."""
    p = np.asarray(pos_ned_m, dtype=float)
    return np.stack([p[..., 1], p[..., 0], -p[..., 2]], axis=-1) / metres_per_unit


def heading_quaternions(heading_deg: ArrayLike) -> F:
    """(n, 4) wxyz rotating a marker that points along scene +x (east) to each heading.

    Heading is clockwise from north; in ENU that is a rotation of (90 deg - heading) about +z.
    """
    h = np.radians(np.asarray(heading_deg, dtype=float))
    yaw = np.pi / 2 - h
    half = yaw / 2
    return np.stack([np.cos(half), np.zeros_like(half), np.zeros_like(half), np.sin(half)], axis=-1)


def rotate_by_quaternion(wxyz: ArrayLike, v: ArrayLike) -> F:
    """Rotate vectors v (..., 3) by unit quaternions wxyz (..., 4)."""
    q = np.asarray(wxyz, dtype=float)
    v = np.asarray(v, dtype=float)
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def dart_mesh() -> tuple[F, NDArray[np.uint32]]:
    """A unit delta-wing (UAV marker) pointing along +x: flat, with a small fin, double-sided."""
    v = np.array(
        [
            [1.0, 0.0, 0.0],  # nose
            [-0.6, 0.7, 0.0],  # left tip
            [-0.3, 0.0, 0.0],  # tail notch
            [-0.6, -0.7, 0.0],  # right tip
            [-0.5, 0.0, 0.35],  # fin top
        ]
    )
    f = np.array([[0, 1, 2], [0, 2, 3], [0, 2, 1], [0, 3, 2], [0, 4, 2], [0, 2, 4]])
    return v, f.astype(np.uint32)


def wedge_mesh() -> tuple[F, NDArray[np.uint32]]:
    """A unit closed wedge (UGV marker) pointing along +x, resting on z = 0."""
    base = np.array([[1.0, 0.0], [-0.7, 0.6], [-0.7, -0.6]])
    return prism_mesh(base, 0.0, 0.5)


def polygon_area(poly_xy: ArrayLike) -> float:
    """Signed shoelace area (positive counter-clockwise)."""
    p = np.asarray(poly_xy, dtype=float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def triangulate_polygon(poly_xy: ArrayLike) -> NDArray[np.int64]:
    """Ear clipping of a simple polygon -> (n - 2, 3) vertex indices, counter-clockwise."""
    p = np.asarray(poly_xy, dtype=float)
    n = len(p)
    if n < 3:
        raise ValueError(f"a polygon needs >= 3 vertices, got {n}")
    order = list(range(n)) if polygon_area(p) > 0 else list(range(n))[::-1]
    tris: list[tuple[int, int, int]] = []

    def cross(a: int, b: int, c: int) -> float:
        return float(
            (p[b, 0] - p[a, 0]) * (p[c, 1] - p[a, 1]) - (p[b, 1] - p[a, 1]) * (p[c, 0] - p[a, 0])
        )

    def inside(pt: int, a: int, b: int, c: int) -> bool:
        return cross(a, b, pt) >= 0 and cross(b, c, pt) >= 0 and cross(c, a, pt) >= 0

    guard = 0
    while len(order) > 3 and guard < 10 * n * n:
        guard += 1
        m = len(order)
        for k in range(m):
            a, b, c = order[k - 1], order[k], order[(k + 1) % m]
            if cross(a, b, c) <= 0:
                continue  # reflex (or degenerate) corner: not an ear
            if any(inside(q, a, b, c) for q in order if q not in (a, b, c)):
                continue
            tris.append((a, b, c))
            del order[k]
            break
        else:  # numerically degenerate remainder: fan it
            break
    for k in range(1, len(order) - 1):
        tris.append((order[0], order[k], order[k + 1]))
    return np.array(tris, dtype=np.int64)


def prism_mesh(poly_xy: ArrayLike, z0: float, z1: float) -> tuple[F, NDArray[np.uint32]]:
    """A closed vertical prism over a simple polygon from z0 to z1 (outward-facing triangles)."""
    p = np.asarray(poly_xy, dtype=float)
    if polygon_area(p) < 0:
        p = p[::-1]
    n = len(p)
    verts = np.concatenate(
        [np.column_stack([p, np.full(n, z0)]), np.column_stack([p, np.full(n, z1)])]
    )
    cap = triangulate_polygon(p)
    faces = [cap[:, ::-1], cap + n]  # bottom faces down, top faces up
    i = np.arange(n)
    j = (i + 1) % n
    faces.append(np.column_stack([i, j, j + n]))
    faces.append(np.column_stack([i, j + n, i + n]))
    return verts, np.concatenate(faces).astype(np.uint32)


def mesh_volume(verts: ArrayLike, faces: ArrayLike) -> float:
    """Signed volume of a closed triangle mesh (divergence theorem); > 0 when outward-facing."""
    v = np.asarray(verts, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def trail_segments(tracks: list[F]) -> tuple[F, NDArray[np.int64]]:
    """Polylines (each (k, 3)) -> (M, 2, 3) segment endpoints and each segment's track index."""
    segs = []
    owner = []
    for idx, t in enumerate(tracks):
        t = np.asarray(t, dtype=float)
        if len(t) < 2:
            continue
        segs.append(np.stack([t[:-1], t[1:]], axis=1))
        owner.append(np.full(len(t) - 1, idx))
    if not segs:
        return np.zeros((0, 2, 3)), np.zeros(0, dtype=np.int64)
    return np.concatenate(segs), np.concatenate(owner)


def marker_size_m(points_ne_m: ArrayLike, fraction: float, lo: float, hi: float) -> float:
    """A marker size that stays visible: a fraction of the points' bounding-box diagonal."""
    p = np.asarray(points_ne_m, dtype=float).reshape(-1, 2)
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) < 2:
        return lo
    diag = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    return float(np.clip(diag * fraction, lo, hi))

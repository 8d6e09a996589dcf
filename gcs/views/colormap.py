"""The one colour map of the faces (matplotlib's viridis at 17 anchors, linear between), numpy
only; within 6/255 of viridis everywhere.

The dashboard (web/js/colormap.js) uses the same anchors, so the PNG from the API, the browser
heat map and the 3D ground texture show a value in the same colour.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

VIRIDIS_ANCHORS = np.array(
    [
        (68, 1, 84),
        (72, 24, 106),
        (71, 45, 123),
        (66, 64, 134),
        (59, 82, 139),
        (51, 99, 141),
        (44, 114, 142),
        (38, 130, 142),
        (33, 145, 140),
        (31, 160, 136),
        (40, 174, 128),
        (63, 188, 115),
        (94, 201, 98),
        (132, 212, 75),
        (173, 220, 48),
        (216, 226, 25),
        (253, 231, 37),
    ],
    dtype=float,
)
NO_DATA_RGB = (40, 40, 40)


def value_range(values: ArrayLike) -> tuple[float, float] | None:
    """(min, max) of the finite values, or None when there are none."""
    v = np.asarray(values, dtype=float)
    fin = v[np.isfinite(v)]
    if fin.size == 0:
        return None
    return float(fin.min()), float(fin.max())


def colorize(
    values: ArrayLike, vmin: float | None = None, vmax: float | None = None
) -> NDArray[np.uint8]:
    """(..., 3) uint8 RGB: linear in [vmin, vmax] (defaults: the finite range), NaN grey.

    A constant field maps to the low end of the map.
    """
    v = np.asarray(values, dtype=float)
    rng = value_range(v)
    lo = vmin if vmin is not None else (rng[0] if rng else 0.0)
    hi = vmax if vmax is not None else (rng[1] if rng else 1.0)
    span = hi - lo
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (v - lo) / span if span > 0 else np.zeros_like(v)
    finite = np.isfinite(u)
    u = np.clip(np.where(finite, u, 0.0), 0.0, 1.0)
    x = u * (len(VIRIDIS_ANCHORS) - 1)
    i = np.minimum(np.floor(x).astype(int), len(VIRIDIS_ANCHORS) - 2)
    f = (x - i)[..., None]
    rgb = VIRIDIS_ANCHORS[i] * (1.0 - f) + VIRIDIS_ANCHORS[i + 1] * f
    rgb = np.where(finite[..., None], rgb, np.array(NO_DATA_RGB, dtype=float))
    return np.rint(rgb).astype(np.uint8)


def north_up(grid: ArrayLike) -> NDArray:
    """A (cells_x, cells_y, ...) grid (row i = north cell i) as an image: row 0 = northmost."""
    return np.asarray(grid)[::-1]

"""Projected L-BFGS: known minima in a box, and the compiled direction equals the reference."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.swarm.optim.projected_lbfgs import _direction, _two_loop, minimize_box


def test_box_constrained_quadratic_has_the_clipped_minimum() -> None:
    # f = |x - c|^2 / 2 with c outside the box: the minimum is c clipped into it
    c = np.array([3.0, -4.0, 0.5, 10.0])
    res = minimize_box(lambda x: (0.5 * float((x - c) @ (x - c)), x - c), np.zeros(4),
                       -np.ones(4), np.ones(4), max_iter=100, ftol=1e-15)  # fmt: skip
    np.testing.assert_allclose(res.x, np.clip(c, -1.0, 1.0), atol=1e-9)


def test_rosenbrock_inside_the_box() -> None:
    def rosen(x: np.ndarray) -> tuple[float, np.ndarray]:
        f = 100.0 * (x[1] - x[0] ** 2) ** 2 + (1.0 - x[0]) ** 2
        g = np.array([-400.0 * x[0] * (x[1] - x[0] ** 2) - 2.0 * (1.0 - x[0]),
                      200.0 * (x[1] - x[0] ** 2)])  # fmt: skip
        return float(f), g

    res = minimize_box(rosen, np.array([-1.2, 1.0]), np.full(2, -2.0), np.full(2, 2.0),
                       max_iter=500, ftol=1e-16, gtol=1e-10)  # fmt: skip
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-6)


@pytest.mark.parametrize("stored", [0, 1, 5, 8])
def test_compiled_direction_equals_the_reference(stored: int) -> None:
    rng = np.random.default_rng(stored)
    dim = 30
    x = rng.uniform(-1.0, 1.0, dim)
    x[:4] = [-1.0, 1.0, -1.0, 1.0]  # on the bounds, some pushed outward
    g = rng.normal(size=dim)
    g[:4] = [2.0, -2.0, -2.0, 2.0]
    g[10] = 0.0
    s_hist = np.zeros((8, dim))
    y_hist = np.zeros((8, dim))
    for m in range(stored):
        s_hist[m] = rng.normal(size=dim)
        y_hist[m] = s_hist[m] * rng.uniform(0.5, 2.0, dim)  # s.y > 0
    d, pg_max, slope = _direction(x, g, -np.ones(dim), np.ones(dim), s_hist, y_hist, stored)
    held = np.array([True, True, False, False] + [False] * (dim - 4))
    free = ~held & (g != 0.0)
    ref = _two_loop(np.where(free, g, 0.0), list(s_hist[:stored]), list(y_hist[:stored]))
    ref[~free] = 0.0
    np.testing.assert_allclose(d, ref, rtol=1e-12, atol=1e-14)
    assert pg_max == pytest.approx(np.max(np.abs(g[free])))
    assert slope == pytest.approx(float(g @ ref))

"""Closest approach of quadratic relative motion: known answers and brute force."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.swarm.closest_approach import closest_approach


def test_straight_pass_at_a_known_miss_distance() -> None:
    # 10 m behind, 3 m to the side, closing at 20 m/s: closest 3 m at t = 0.5 s
    m, t = closest_approach(np.array([-10.0, 3.0]), np.array([20.0, 0.0]), np.zeros(2), 1.0)
    assert m == pytest.approx(9.0, abs=1e-12)
    assert t == pytest.approx(0.5, abs=1e-12)


def test_the_interval_ends_bound_the_search() -> None:
    # the same pass cut short at 0.2 s: the closest point is the end, 6 m behind
    m, t = closest_approach(np.array([-10.0, 3.0]), np.array([20.0, 0.0]), np.zeros(2), 0.2)
    assert m == pytest.approx(36.0 + 9.0)
    assert t == pytest.approx(0.2)
    # moving apart: the start
    m, t = closest_approach(np.array([5.0, 0.0]), np.array([1.0, 0.0]), np.zeros(2), 3.0)
    assert (m, t) == (pytest.approx(25.0), 0.0)


def test_braking_to_a_stop_short_of_contact() -> None:
    # closing at 10 m/s from 8 m with 10 m/s^2 of relative deceleration: stops at 3 m, t = 1 s
    m, t = closest_approach(
        np.array([8.0, 0.0]), np.array([-10.0, 0.0]), np.array([10.0, 0.0]), 2.0
    )
    assert np.sqrt(m) == pytest.approx(3.0, abs=1e-9)
    assert t == pytest.approx(1.0, abs=1e-6)


def test_two_local_minima_pick_the_global_one() -> None:
    # a path that bends back: two local minima of the distance on the interval
    r = np.array([[1.0, 0.5]])
    v = np.array([[-4.0, -1.0]])
    a = np.array([[4.0, 1.2]])
    m, _t = closest_approach(r, v, a, np.array([2.0]))
    tt = np.linspace(0.0, 2.0, 200_001)
    p = r + v * tt[:, None] + 0.5 * a * tt[:, None] ** 2
    brute = np.min(np.sum(p * p, axis=-1))
    assert m[0] == pytest.approx(brute, abs=1e-9)
    assert m[0] <= brute + 1e-15


def test_random_problems_match_dense_sampling() -> None:
    rng = np.random.default_rng(0)
    n = 4000
    r = rng.normal(0.0, 10.0, (n, 2))
    v = rng.normal(0.0, 10.0, (n, 2))
    a = rng.normal(0.0, 10.0, (n, 2))
    a[:50] = 0.0  # straight lines
    v[50:100] = 0.0
    a[100:150] *= 1e-9  # nearly straight (the cubic's leading coefficient vanishes)
    h = rng.uniform(0.1, 3.0, n)
    m, t = closest_approach(r, v, a, h)
    tt = np.linspace(0.0, 1.0, 4001)[None, :] * h[:, None]
    p = r[:, None] + v[:, None] * tt[..., None] + 0.5 * a[:, None] * tt[..., None] ** 2
    brute = np.min(np.sum(p * p, axis=-1), axis=1)
    assert np.all(m <= brute + 1e-9)  # never above a sampled point
    # and no deeper than the sampling resolution allows
    assert np.all(brute - m <= 1e-3 * np.maximum(brute, 1.0))
    q = r + v * t[:, None] + 0.5 * a * (t * t)[:, None]
    np.testing.assert_allclose(np.sum(q * q, axis=-1), m, rtol=1e-10, atol=1e-15)
    assert np.all((t >= 0.0) & (t <= h))


def test_envelope_gradient_matches_finite_differences() -> None:
    rng = np.random.default_rng(1)
    r, v, a = rng.normal(0.0, 5.0, (3, 200, 2))
    h = 1.0
    _m, t = closest_approach(r, v, a, h)
    p = r + v * t[:, None] + 0.5 * a * (t * t)[:, None]
    analytic = {"r": 2 * p, "v": 2 * p * t[:, None], "a": p * (t * t)[:, None]}
    eps = 1e-6
    for name, arr in (("r", r), ("v", v), ("a", a)):
        for c in range(2):
            bump = np.zeros_like(arr)
            bump[:, c] = eps
            args_p = {"r": r, "v": v, "a": a}
            args_m = {"r": r, "v": v, "a": a}
            args_p[name] = arr + bump
            args_m[name] = arr - bump
            fd = (closest_approach(**args_p, h=h)[0] - closest_approach(**args_m, h=h)[0]) / (
                2 * eps
            )
            np.testing.assert_allclose(analytic[name][:, c], fd, rtol=1e-6, atol=1e-7)

"""PSO (6.5, inertia-weight form) on standard test functions."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.flocking import PsoConfig
from gcs.swarm.optim.pso import pso_minimize


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum((x - 0.7) ** 2, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def test_sphere_with_the_chapter_parameters() -> None:
    res = pso_minimize(
        sphere, -5 * np.ones(5), 5 * np.ones(5), PsoConfig(), np.random.default_rng(1)
    )
    assert res.value < 1e-2
    np.testing.assert_allclose(res.x, 0.7, atol=0.05)
    assert res.evaluations == 20 * 81
    assert np.all(np.diff(res.history) <= 0.0)  # the global best never gets worse


def test_rosenbrock_2d_with_the_chapter_parameters_and_a_larger_budget() -> None:
    lo, hi = -2 * np.ones(2), 2 * np.ones(2)
    res = pso_minimize(rosenbrock, lo, hi, PsoConfig(), np.random.default_rng(1))
    assert res.value < 1e-2
    big = PsoConfig(particles=40, iterations=400)
    res = pso_minimize(rosenbrock, lo, hi, big, np.random.default_rng(1))
    assert res.value < 1e-10
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=1e-5)


def test_seeded_determinism() -> None:
    lo, hi = -5 * np.ones(4), 5 * np.ones(4)
    a = pso_minimize(rosenbrock, lo, hi, PsoConfig(), np.random.default_rng(7))
    b = pso_minimize(rosenbrock, lo, hi, PsoConfig(), np.random.default_rng(7))
    c = pso_minimize(rosenbrock, lo, hi, PsoConfig(), np.random.default_rng(8))
    np.testing.assert_array_equal(a.x, b.x)
    assert a.value == b.value
    assert not np.array_equal(a.x, c.x)


def test_bounds_are_respected_when_the_optimum_lies_outside() -> None:
    res = pso_minimize(
        lambda x: np.sum((x - 3.0) ** 2, axis=1),
        -np.ones(3),
        np.ones(3),
        PsoConfig(),
        np.random.default_rng(2),
    )
    np.testing.assert_allclose(res.x, 1.0, atol=1e-9)


def test_init_seeds_particles() -> None:
    seen = []

    def f(x: np.ndarray) -> np.ndarray:
        seen.append(x.copy())
        return sphere(x)

    init = np.full((1, 3), 0.7)
    res = pso_minimize(
        f,
        -5 * np.ones(3),
        5 * np.ones(3),
        PsoConfig(),
        np.random.default_rng(0),
        init=init,
        iterations=3,
    )
    np.testing.assert_array_equal(seen[0][0], init[0])
    assert res.value == 0.0


def test_bad_bounds_raise() -> None:
    with pytest.raises(ValueError, match="upper must be >= lower"):
        pso_minimize(sphere, np.ones(2), -np.ones(2), PsoConfig(), np.random.default_rng(0))
    with pytest.raises(ValueError, match="init must have 2 columns"):
        pso_minimize(
            sphere,
            -np.ones(2),
            np.ones(2),
            PsoConfig(),
            np.random.default_rng(0),
            init=np.zeros((1, 3)),
        )

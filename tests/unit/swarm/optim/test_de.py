"""Differential evolution (gcs.swarm.optim.de): known optima of standard functions, determinism."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from gcs.swarm.optim.de import minimize_de

Fn = Callable[[np.ndarray], np.ndarray]


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum((x - 0.3) ** 2, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    return 10.0 * x.shape[1] + np.sum(x * x - 10.0 * np.cos(2.0 * np.pi * x), axis=1)


def ackley(x: np.ndarray) -> np.ndarray:
    d = x.shape[1]
    return (
        -20.0 * np.exp(-0.2 * np.sqrt(np.sum(x * x, axis=1) / d))
        - np.exp(np.sum(np.cos(2.0 * np.pi * x), axis=1) / d)
        + 20.0
        + np.e
    )


CASES = [
    ("sphere", sphere, 10, 5.0, np.full(10, 0.3), 300, 30),
    ("rosenbrock", rosenbrock, 4, 2.0, np.ones(4), 1000, 40),
    ("rastrigin", rastrigin, 4, 5.12, np.zeros(4), 800, 40),
    ("ackley", ackley, 6, 5.0, np.zeros(6), 500, 30),
]


@pytest.mark.parametrize(("name", "fn", "dim", "bound", "x_star", "gens", "pop"), CASES)
def test_rand1bin_finds_the_known_optimum(
    name: str, fn: Fn, dim: int, bound: float, x_star: np.ndarray, gens: int, pop: int
) -> None:
    res = minimize_de(
        fn,
        [-bound] * dim,
        [bound] * dim,
        np.random.default_rng(3),
        population=pop,
        generations=gens,
        f=0.6,
        cr=0.9,
        strategy="rand1bin",
    )
    assert res.x == pytest.approx(x_star, abs=1e-3), name
    assert res.f == pytest.approx(0.0, abs=1e-5)


@pytest.mark.parametrize("strategy", ["best1bin", "current_to_best1bin"])
def test_other_strategies_solve_sphere_and_ackley(strategy: str) -> None:
    for fn, x_star in ((sphere, np.full(5, 0.3)), (ackley, np.zeros(5))):
        res = minimize_de(
            fn,
            [-5.0] * 5,
            [5.0] * 5,
            np.random.default_rng(4),
            population=24,
            generations=300,
            strategy=strategy,
            f_dither=0.2,  # type: ignore[arg-type]
        )
        assert res.x == pytest.approx(x_star, abs=1e-3)


def test_history_is_monotone_and_bounds_hold() -> None:
    seen: list[np.ndarray] = []

    def fn(x: np.ndarray) -> np.ndarray:
        seen.append(x.copy())
        return sphere(x)

    res = minimize_de(fn, [-1.0] * 3, [0.5] * 3, np.random.default_rng(0), generations=50)
    assert np.all(np.diff(res.history) <= 0.0)
    allx = np.concatenate(seen)
    assert allx.min() >= -1.0 and allx.max() <= 0.5
    assert res.nfev == allx.shape[0] == 24 * 51


def test_seeded_runs_are_identical_and_seeds_differ() -> None:
    def run(seed: int) -> np.ndarray:
        return minimize_de(
            rastrigin, [-5.0] * 3, [5.0] * 3, np.random.default_rng(seed), generations=20
        ).population

    assert np.array_equal(run(9), run(9))
    assert not np.array_equal(run(9), run(10))


def test_warm_start_is_never_lost() -> None:
    # elitism: an injected optimum survives any number of generations
    res = minimize_de(
        rastrigin,
        [-5.0] * 6,
        [5.0] * 6,
        np.random.default_rng(1),
        generations=3,
        init=np.zeros((1, 6)),
    )
    assert res.f == 0.0


def test_bad_arguments_name_the_field() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="upper"):
        minimize_de(sphere, [1.0], [0.0], rng)
    with pytest.raises(ValueError, match="population"):
        minimize_de(sphere, [0.0], [1.0], rng, population=3)
    with pytest.raises(ValueError, match="init"):
        minimize_de(sphere, [0.0, 0.0], [1.0, 1.0], rng, init=np.zeros((1, 3)))

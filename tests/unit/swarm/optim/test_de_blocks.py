"""Block DE (gcs.swarm.optim.de_blocks): known optima, compiled step = interpreted step, seeds."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.swarm.optim.de_blocks import _select, _trial, minimize_de_blocks

TARGET = np.array([0.3, -0.2, 0.5])


def sphere_blocks(x: np.ndarray) -> np.ndarray:
    """Four 3-variable blocks, each a sphere around TARGET: optimum 0 at TARGET repeated."""
    return np.sum((x.reshape(len(x), 4, 3) - TARGET) ** 2, axis=2)


def rastrigin_blocks(x: np.ndarray) -> np.ndarray:
    """Two 2-variable Rastrigin blocks: optimum 0 at the origin."""
    z = x.reshape(len(x), 2, 2)
    return 20.0 + np.sum(z * z - 10.0 * np.cos(2.0 * np.pi * z), axis=2)


@pytest.mark.parametrize("strategy", ["rand1bin", "best1bin", "current_to_best1bin"])
def test_separable_sphere_reaches_its_known_optimum(strategy: str) -> None:
    res = minimize_de_blocks(
        sphere_blocks,
        -np.ones(12),
        np.ones(12),
        4,
        np.random.default_rng(0),
        population=24,
        generations=150,
        f=0.6,
        f_dither=0.2,
        strategy=strategy,  # type: ignore[arg-type]
    )
    assert res.x == pytest.approx(np.tile(TARGET, 4), abs=1e-3)
    assert res.f == pytest.approx(0.0, abs=1e-5)
    assert np.all(np.diff(res.history) <= 1e-12)  # per-block elitism: never worse


def test_rastrigin_blocks_find_the_global_minimum() -> None:
    res = minimize_de_blocks(
        rastrigin_blocks, [-5.12] * 4, [5.12] * 4, 2, np.random.default_rng(3), 30, 200, cr=0.5
    )
    assert res.x == pytest.approx(np.zeros(4), abs=1e-3)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_generation_step_equals_the_interpreted_code(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, dim, blocks = 10, 6, 3
    pop = rng.uniform(-1.0, 1.0, (n, dim))
    fit = rng.random((n, blocks))
    args = (
        rng.random((n, n)),
        rng.random((n, dim)),
        rng.integers(0, dim // blocks, (n, blocks)),
        0.7,
        rng.random((n, dim)),
        -np.ones(dim),
        np.ones(dim),
    )
    for code in (0, 1, 2):
        fg = float(rng.uniform(0.4, 1.6))  # large F: some trials leave the box and bounce
        fast = _trial(pop, fit, code, fg, *args)
        slow = _trial.py_func(pop, fit, code, fg, *args)
        assert np.array_equal(fast, slow)
        assert fast.min() >= -1.0 and fast.max() <= 1.0
    trial, f_trial = rng.uniform(-1.0, 1.0, (n, dim)), rng.random((n, blocks))
    p1, f1, p2, f2 = pop.copy(), fit.copy(), pop.copy(), fit.copy()
    assert _select(p1, f1, trial, f_trial) == _select.py_func(p2, f2, trial, f_trial)
    assert np.array_equal(p1, p2) and np.array_equal(f1, f2)
    assert np.array_equal(f1, np.minimum(fit, f_trial))  # each block keeps the better one


def test_selection_is_per_block() -> None:
    # trial row 0 improves block 0 only, and must take only block 0's variables
    pop = np.zeros((4, 4))
    fit = np.ones((4, 2))
    trial = np.full((4, 4), 9.0)
    f_trial = np.array([[0.5, 2.0], [2.0, 2.0], [2.0, 2.0], [2.0, 2.0]])
    assert _select(pop, fit, trial, f_trial) == 1.5
    assert pop[0].tolist() == [9.0, 9.0, 0.0, 0.0]
    assert fit[0].tolist() == [0.5, 1.0]
    assert not pop[1:].any()


def test_seeded_runs_are_identical_and_seeds_differ() -> None:
    def run(seed: int) -> np.ndarray:
        return minimize_de_blocks(
            rastrigin_blocks, [-5.0] * 4, [5.0] * 4, 2, np.random.default_rng(seed), 12, 10
        ).population

    assert np.array_equal(run(7), run(7))
    assert not np.array_equal(run(7), run(8))


def test_warm_start_is_never_lost_and_bounds_hold() -> None:
    seen: list[np.ndarray] = []

    def fn(x: np.ndarray) -> np.ndarray:
        seen.append(x.copy())
        return rastrigin_blocks(x)

    res = minimize_de_blocks(
        fn, [-1.0] * 4, [0.5] * 4, 2, np.random.default_rng(1), 12, 5, f=1.5, init=np.zeros((1, 4))
    )
    assert res.f == 0.0
    allx = np.concatenate(seen)
    assert allx.min() >= -1.0 and allx.max() <= 0.5
    assert res.nfev == allx.shape[0] == 12 * 6 + 2


def test_bad_arguments_name_the_field() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="upper"):
        minimize_de_blocks(sphere_blocks, [1.0] * 12, [0.0] * 12, 4, rng)
    with pytest.raises(ValueError, match="n_blocks"):
        minimize_de_blocks(sphere_blocks, [0.0] * 12, [1.0] * 12, 5, rng)
    with pytest.raises(ValueError, match="population"):
        minimize_de_blocks(sphere_blocks, [0.0] * 12, [1.0] * 12, 4, rng, population=3)
    with pytest.raises(ValueError, match="strategy"):
        minimize_de_blocks(sphere_blocks, [0.0] * 12, [1.0] * 12, 4, rng, strategy="x")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="init"):
        minimize_de_blocks(sphere_blocks, [0.0] * 12, [1.0] * 12, 4, rng, init=np.zeros((1, 3)))

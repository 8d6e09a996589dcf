"""Differential evolution (Storn & Price 1997), vectorized over the population.

One objective call per generation evaluates the whole trial population (shape (NP, D) -> (NP,)),
so the per-generation cost is a handful of numpy operations, not a Python loop over
individuals. Strategies: rand/1/bin (the classic), best/1/bin and current-to-best/1/bin;
optional dither draws F uniformly from [f - f_dither, f + f_dither] each generation. Trials
outside the bounds are bounced back between the parent and the violated bound. Selection is
greedy and elitist, so a warm-start individual in `init` is never lost. The variant with
selection per block of variables (the search planner's) is gcs/swarm/optim/de_blocks.py.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
Strategy = Literal["rand1bin", "best1bin", "current_to_best1bin"]


@dataclass(frozen=True)
class DeResult:
    """Best point, its value, the final population and the best value after each generation."""

    x: Array
    f: float
    population: Array
    fitness: Array
    nfev: int
    history: Array


def _distinct_others(rng: np.random.Generator, n: int, k: int) -> NDArray[np.int64]:
    """(n, k) indices, row i holding k distinct members other than i."""
    keys = rng.random((n, n))
    np.fill_diagonal(keys, np.inf)
    return np.argpartition(keys, k - 1, axis=1)[:, :k] if k < n - 1 else np.argsort(keys, 1)[:, :k]


def minimize_de(
    objective: Callable[[Array], Array],
    lower: ArrayLike,
    upper: ArrayLike,
    rng: np.random.Generator,
    population: int = 24,
    generations: int = 30,
    f: float = 0.6,
    f_dither: float = 0.0,
    cr: float = 0.9,
    strategy: Strategy = "rand1bin",
    init: ArrayLike | None = None,
) -> DeResult:
    """Minimize a vectorized objective over the box [lower, upper].

    init: optional (m, D) individuals placed first in the initial population (warm start);
    the rest is uniform in the box.
    """
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    if lo.shape != hi.shape or lo.ndim != 1:
        raise ValueError(f"lower/upper: expected equal 1-D shapes, got {lo.shape}, {hi.shape}")
    if np.any(hi < lo):
        raise ValueError("upper: must be >= lower in every dimension")
    if population < 4:
        raise ValueError(f"population: need >= 4 individuals, got {population}")
    dim = lo.size
    pop = lo + rng.random((population, dim)) * (hi - lo)
    if init is not None:
        seeds = np.atleast_2d(np.asarray(init, dtype=float))[:population]
        if seeds.shape[1] != dim:
            raise ValueError(f"init: expected {dim} columns, got {seeds.shape[1]}")
        pop[: len(seeds)] = np.clip(seeds, lo, hi)
    fit = np.asarray(objective(pop), dtype=float)
    nfev = population
    history = np.empty(generations)
    rows = np.arange(population)
    for g in range(generations):
        best = int(np.argmin(fit))
        fg = f if f_dither <= 0.0 else rng.uniform(f - f_dither, f + f_dither)
        if strategy == "rand1bin":
            r = _distinct_others(rng, population, 3)
            mutant = pop[r[:, 0]] + fg * (pop[r[:, 1]] - pop[r[:, 2]])
        elif strategy == "best1bin":
            r = _distinct_others(rng, population, 2)
            mutant = pop[best] + fg * (pop[r[:, 0]] - pop[r[:, 1]])
        elif strategy == "current_to_best1bin":
            r = _distinct_others(rng, population, 2)
            mutant = pop + fg * (pop[best] - pop) + fg * (pop[r[:, 0]] - pop[r[:, 1]])
        else:
            raise ValueError(f"strategy: unknown {strategy!r}")
        cross = rng.random((population, dim)) < cr
        cross[rows, rng.integers(0, dim, population)] = True
        trial = np.where(cross, mutant, pop)
        below = trial < lo
        above = trial > hi
        if np.any(below | above):
            u = rng.random((population, dim))
            trial = np.where(below, lo + u * (pop - lo), trial)
            trial = np.where(above, hi - u * (hi - pop), trial)
        f_trial = np.asarray(objective(trial), dtype=float)
        nfev += population
        better = f_trial <= fit
        pop[better] = trial[better]
        fit[better] = f_trial[better]
        history[g] = fit.min()
    best = int(np.argmin(fit))
    return DeResult(
        x=pop[best].copy(),
        f=float(fit[best]),
        population=pop,
        fitness=fit,
        nfev=nfev,
        history=history,
    )

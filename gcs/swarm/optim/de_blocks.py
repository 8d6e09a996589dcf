"""Differential evolution with selection per block of variables, its generation step compiled.

For an objective that is a sum of per-block terms (the search planner's J is a sum over UAVs
plus weak pair terms): mutation and crossover act on whole vectors as in gcs.swarm.optim.de,
but a trial's block replaces the target's block whenever that block's cost is lower, so one
population runs n_blocks cooperating low-dimensional DEs sharing one batched evaluation per
generation. For a separable objective this is exact; weak couplings are scored in the context
of the trial vector.

The search planner runs ~12 generations of 24 vectors per decision, where numpy's per-call
overhead on such small arrays cost as much as the compiled objective; so every random number
of the run is drawn from the numpy Generator up front (seeded runs stay reproducible), and
each generation's mutation, crossover, bounce-back and selection is one compiled loop
(`_trial`, `_select`; their `.py_func` is the same code interpreted).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from gcs.swarm.optim.de import DeResult, Strategy

Array = NDArray[np.float64]

_STRATEGY_CODE = {"rand1bin": 0, "best1bin": 1, "current_to_best1bin": 2}


@njit(cache=True, nogil=True)
def _smallest_others(keys: Array, i: int, k: int) -> NDArray[np.int64]:
    """Indices of the k smallest keys other than keys[i], ascending: k distinct random others."""
    out = np.empty(k, dtype=np.int64)
    taken = 0
    for _ in range(k):
        best = -1
        for j in range(keys.shape[0]):
            if j == i:
                continue
            skip = False
            for t in range(taken):
                if out[t] == j:
                    skip = True
            if not skip and (best < 0 or keys[j] < keys[best]):
                best = j
        out[taken] = best
        taken += 1
    return out


@njit(cache=True, nogil=True)
def _trial(
    pop: Array,
    fit: Array,
    strategy: int,
    fg: float,
    keys: Array,
    cross_u: Array,
    forced: NDArray[np.int64],
    cr: float,
    bounce_u: Array,
    lo: Array,
    hi: Array,
) -> Array:
    """One generation's trial vectors (mutation, binomial crossover, bounce-back)."""
    n, dim = pop.shape
    n_blocks = fit.shape[1]
    width = dim // n_blocks
    best = np.empty(dim)
    for b in range(n_blocks):
        k = 0
        for i in range(1, n):
            if fit[i, b] < fit[k, b]:
                k = i
        best[b * width : (b + 1) * width] = pop[k, b * width : (b + 1) * width]
    n_diff = 3 if strategy == 0 else 2
    trial = np.empty_like(pop)
    for i in range(n):
        r = _smallest_others(keys[i], i, n_diff)
        a, c = r[n_diff - 2], r[n_diff - 1]
        for d in range(dim):
            diff = pop[a, d] - pop[c, d]
            if strategy == 0:
                m = pop[r[0], d] + fg * diff
            elif strategy == 1:
                m = best[d] + fg * diff
            else:
                m = pop[i, d] + fg * (best[d] - pop[i, d]) + fg * diff
            # at least one crossed gene per block, as bin crossover guarantees per vector
            crossed = cross_u[i, d] < cr or d % width == forced[i, d // width]
            t = m if crossed else pop[i, d]
            if t < lo[d]:
                t = lo[d] + bounce_u[i, d] * (pop[i, d] - lo[d])
            elif t > hi[d]:
                t = hi[d] - bounce_u[i, d] * (hi[d] - pop[i, d])
            trial[i, d] = t
    return trial


@njit(cache=True, nogil=True)
def _select(pop: Array, fit: Array, trial: Array, f_trial: Array) -> float:
    """Greedy per-block selection in place; returns the best total cost after it."""
    n, dim = pop.shape
    n_blocks = fit.shape[1]
    width = dim // n_blocks
    best = np.inf
    for i in range(n):
        total = 0.0
        for b in range(n_blocks):
            if f_trial[i, b] <= fit[i, b]:
                fit[i, b] = f_trial[i, b]
                pop[i, b * width : (b + 1) * width] = trial[i, b * width : (b + 1) * width]
            total += fit[i, b]
        best = min(best, total)
    return best


def minimize_de_blocks(
    objective: Callable[[Array], Array],
    lower: ArrayLike,
    upper: ArrayLike,
    n_blocks: int,
    rng: np.random.Generator,
    population: int = 24,
    generations: int = 30,
    f: float = 0.6,
    f_dither: float = 0.0,
    cr: float = 0.9,
    strategy: Strategy = "rand1bin",
    init: ArrayLike | None = None,
) -> DeResult:
    """Minimize sum over blocks of objective(x) (shape (NP, n_blocks)) over [lower, upper].

    The D variables split into n_blocks equal consecutive blocks. init: optional (m, D)
    individuals placed first in the initial population (warm start; selection is elitist per
    block, so they are never lost). Returns the best row by total cost of the final population
    or the best per-block recombination, whichever the objective scores lower.
    """
    lo = np.ascontiguousarray(lower, dtype=float)
    hi = np.ascontiguousarray(upper, dtype=float)
    dim = lo.size
    if lo.shape != hi.shape or lo.ndim != 1:
        raise ValueError(f"lower/upper: expected equal 1-D shapes, got {lo.shape}, {hi.shape}")
    if np.any(hi < lo):
        raise ValueError("upper: must be >= lower in every dimension")
    if n_blocks < 1 or dim % n_blocks:
        raise ValueError(f"n_blocks: {n_blocks} does not divide the {dim} variables")
    if population < 4:
        raise ValueError(f"population: need >= 4 individuals, got {population}")
    code = _STRATEGY_CODE.get(strategy)
    if code is None:
        raise ValueError(f"strategy: unknown {strategy!r}")
    width = dim // n_blocks
    pop = lo + rng.random((population, dim)) * (hi - lo)
    if init is not None:
        seeds = np.atleast_2d(np.asarray(init, dtype=float))[:population]
        if seeds.shape[1] != dim:
            raise ValueError(f"init: expected {dim} columns, got {seeds.shape[1]}")
        pop[: len(seeds)] = np.clip(seeds, lo, hi)
    # every draw of the run, up front
    g = generations
    fg = np.full(g, f) if f_dither <= 0.0 else rng.uniform(f - f_dither, f + f_dither, g)
    keys = rng.random((g, population, population))
    cross_u = rng.random((g, population, dim))
    forced = rng.integers(0, width, (g, population, n_blocks))
    bounce_u = rng.random((g, population, dim))
    fit = np.array(objective(pop), dtype=float, order="C")
    nfev = population
    history = np.empty(generations)
    for k in range(generations):
        trial = _trial(
            pop, fit, code, float(fg[k]), keys[k], cross_u[k], forced[k], cr, bounce_u[k], lo, hi
        )
        f_trial = np.ascontiguousarray(objective(trial), dtype=float)
        nfev += population
        history[k] = _select(pop, fit, trial, f_trial)
    block_of = np.repeat(np.arange(n_blocks), width)
    combo = pop[np.argmin(fit, axis=0)[block_of], np.arange(dim)]
    cand = np.stack([pop[int(np.argmin(fit.sum(axis=1)))], combo])
    f_cand = np.asarray(objective(cand), dtype=float).sum(axis=1)
    nfev += 2
    best = int(np.argmin(f_cand))
    return DeResult(
        x=cand[best].copy(),
        f=float(f_cand[best]),
        population=pop,
        fitness=fit.sum(axis=1),
        nfev=nfev,
        history=history,
    )


def warm_up() -> None:
    """Compile (or load from numba's cache) the generation step on a tiny separable problem."""
    minimize_de_blocks(lambda x: x * x, [-1.0, -1.0], [1.0, 1.0], 2, np.random.default_rng(0), 4, 1)

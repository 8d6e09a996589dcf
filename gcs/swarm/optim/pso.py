"""Particle swarm optimization (6.5) on any box-bounded objective, vectorized over particles.

Erratum (README errata): 6.5 is printed in constriction form (chi multiplies the whole
update) while section 6.2.4 gives inertia-weight parameters (w from 1.2 to 0.1). We implement
the inertia-weight form the parameters belong to:
    V <- w(t) V + c1 r1 (P_i - X) + c2 r2 (P_g - X),  |V| <= vp_max per coordinate,
    X <- clip(X + V, lower, upper),  w(t) linear from w_max to w_min over the iterations.
The objective takes a batch X (P, D) and returns (P,) values.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import PsoConfig

Array = NDArray[np.float64]
BatchObjective = Callable[[Array], Array]


@dataclass(frozen=True)
class PsoResult:
    """Best point, its value, the best value after each iteration, and evaluations used."""

    x: Array
    value: float
    history: Array
    evaluations: int


def pso_minimize(
    objective: BatchObjective,
    lower: Array,
    upper: Array,
    cfg: PsoConfig,
    rng: np.random.Generator,
    init: Array | None = None,
    particles: int | None = None,
    iterations: int | None = None,
) -> PsoResult:
    """Minimize `objective` over the box [lower, upper] (each (D,)).

    `init` (M, D) seeds the first M particles (the rest are uniform in the box), which is how
    the memetic variant injects the previous plan and the gradient solution. `particles` and
    `iterations` override the config's counts.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1:
        raise ValueError(f"lower/upper must be equal 1-D shapes, got {lower.shape}, {upper.shape}")
    if np.any(upper < lower):
        raise ValueError("upper must be >= lower in every coordinate")
    n_particles = cfg.particles if particles is None else particles
    n_iter = cfg.iterations if iterations is None else iterations
    if n_particles < 1 or n_iter < 0:
        raise ValueError(f"particles must be >= 1 and iterations >= 0, got {n_particles}, {n_iter}")
    dim = lower.shape[0]
    x = rng.uniform(lower, upper, size=(n_particles, dim))
    if init is not None:
        seeds = np.atleast_2d(np.asarray(init, dtype=float))
        if seeds.shape[1] != dim:
            raise ValueError(f"init must have {dim} columns, got {seeds.shape}")
        m = min(len(seeds), n_particles)
        x[:m] = np.clip(seeds[:m], lower, upper)
    vmax = cfg.velocity_max
    v = rng.uniform(-vmax, vmax, size=(n_particles, dim))
    f = np.asarray(objective(x), dtype=float)
    p_best, f_best = x.copy(), f.copy()
    g = int(np.argmin(f_best))
    history = np.empty(n_iter)
    evaluations = n_particles
    for it in range(n_iter):
        w = cfg.w_max - (cfg.w_max - cfg.w_min) * it / max(n_iter - 1, 1)
        r1 = rng.random((n_particles, dim))
        r2 = rng.random((n_particles, dim))
        v = w * v + cfg.c1 * r1 * (p_best - x) + cfg.c2 * r2 * (p_best[g] - x)
        np.clip(v, -vmax, vmax, out=v)
        x = x + v
        hit = (x < lower) | (x > upper)
        np.clip(x, lower, upper, out=x)
        v[hit] = 0.0
        f = np.asarray(objective(x), dtype=float)
        evaluations += n_particles
        better = f < f_best
        p_best[better] = x[better]
        f_best[better] = f[better]
        g = int(np.argmin(f_best))
        history[it] = f_best[g]
    return PsoResult(
        x=p_best[g].copy(), value=float(f_best[g]), history=history, evaluations=evaluations
    )

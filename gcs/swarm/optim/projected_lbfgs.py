"""Projected L-BFGS for box-bounded smooth problems (the RHC's "gradient" optimizer).

Why not scipy's L-BFGS-B: since scipy 1.15 (the C port) it runs 10-30x slower per iteration
when OpenBLAS may use several threads on a busy machine (scipy/scipy#22438; measured here:
105 ms vs 3.4 ms for 40 iterations on 60 variables), and we must not change a process-wide
BLAS setting from library code. Box constraints on accelerations are the only constraints, so
a projected quasi-Newton method is enough:
- active set: variables on a bound whose gradient pushes outward are frozen this iteration;
- direction: the L-BFGS two-loop recursion on the free variables (steepest descent if that
  is not a descent direction);
- step: backtracking on the projected path x(a) = clip(x + a d) with the Armijo condition;
- stop: projected-gradient norm <= gtol, relative decrease <= ftol, or max_iter.
The direction (projection, active set, two-loop recursion over the stored pairs) is one
compiled call per iteration (`_direction`, numba); `_two_loop` is its numpy reference.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]
ValueAndGrad = Callable[[Array], tuple[float, Array]]


@dataclass(frozen=True)
class BoxResult:
    """The minimizer found, its value, iterations, evaluations and why it stopped."""

    x: Array
    fun: float
    nit: int
    nfev: int
    message: str


def _projected_gradient(x: Array, g: Array, lower: Array, upper: Array) -> Array:
    pg = g.copy()
    pg[(x <= lower) & (g > 0.0)] = 0.0
    pg[(x >= upper) & (g < 0.0)] = 0.0
    return pg


def minimize_box(
    fun: ValueAndGrad,
    x0: Array,
    lower: Array,
    upper: Array,
    max_iter: int = 50,
    ftol: float = 1e-7,
    gtol: float = 1e-6,
    memory: int = 8,
    max_backtracks: int = 20,
    max_fev: int | None = None,
) -> BoxResult:
    """Minimize fun over lower <= x <= upper from x0 (clipped into the box); `max_fev` caps
    the evaluations of fun (an equal-compute budget)."""
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    x = np.clip(np.asarray(x0, dtype=float).ravel(), lower, upper)
    f, g = fun(x)
    nfev = 1
    s_hist = np.zeros((memory, x.size))
    y_hist = np.zeros((memory, x.size))
    stored = 0
    message = "max_iter"
    nit = 0
    for nit in range(1, max_iter + 1):
        if max_fev is not None and nfev >= max_fev:
            message = "max_fev"
            nit -= 1
            break
        d, pg_max, slope = _direction(x, g, lower, upper, s_hist, y_hist, stored)
        if pg_max <= gtol:
            message = "gtol"
            nit -= 1
            break
        if slope >= 0.0:
            d = -_projected_gradient(x, g, lower, upper)
            slope = float(g @ d)
            stored = 0
        step = 1.0
        accepted = False
        for _ in range(max_backtracks):
            x_new = np.clip(x + step * d, lower, upper)
            f_new, g_new = fun(x_new)
            nfev += 1
            if f_new <= f + 1e-4 * float(g @ (x_new - x)) and f_new <= f:
                accepted = True
                break
            if max_fev is not None and nfev >= max_fev:
                break
            step *= 0.5
        if not accepted:
            message = "line search failed"
            break
        s = x_new - x
        y = g_new - g
        if float(s @ y) > 1e-12 * float(y @ y):
            if stored == memory:
                s_hist[:-1] = s_hist[1:]
                y_hist[:-1] = y_hist[1:]
                stored -= 1
            s_hist[stored] = s
            y_hist[stored] = y
            stored += 1
        decrease = f - f_new
        x, f, g = x_new, f_new, g_new
        if decrease <= ftol * max(abs(f), 1.0):
            message = "ftol"
            break
    return BoxResult(x=x, fun=float(f), nit=nit, nfev=nfev, message=message)


@njit(cache=True)
def _direction(
    x: Array, g: Array, lower: Array, upper: Array, s_hist: Array, y_hist: Array, stored: int
) -> tuple[Array, float, float]:
    """(d, max |projected gradient|, g.d): the L-BFGS direction on the free variables
    (those not on a bound the gradient pushes against), 0 on the others."""
    dim = x.size
    q = np.empty(dim)
    free = np.empty(dim, dtype=np.bool_)
    pg_max = 0.0
    g_norm_sq = 0.0
    for k in range(dim):
        held = (x[k] <= lower[k] and g[k] > 0.0) or (x[k] >= upper[k] and g[k] < 0.0)
        free[k] = not held and g[k] != 0.0
        q[k] = g[k] if free[k] else 0.0
        if free[k]:
            pg_max = max(pg_max, abs(g[k]))
            g_norm_sq += g[k] * g[k]
    alphas = np.empty(stored)
    rhos = np.empty(stored)
    for m in range(stored - 1, -1, -1):
        rhos[m] = 1.0 / np.dot(y_hist[m], s_hist[m])
        alphas[m] = rhos[m] * np.dot(s_hist[m], q)
        q -= alphas[m] * y_hist[m]
    if stored:
        last = stored - 1
        q *= np.dot(s_hist[last], y_hist[last]) / np.dot(y_hist[last], y_hist[last])
    else:
        q *= 1.0 / max(np.sqrt(g_norm_sq), 1.0)
    for m in range(stored):
        b = rhos[m] * np.dot(y_hist[m], q)
        q += (alphas[m] - b) * s_hist[m]
    slope = 0.0
    for k in range(dim):
        q[k] = -q[k] if free[k] else 0.0
        slope += g[k] * q[k]
    return q, pg_max, slope


def _two_loop(g: Array, s_hist: list[Array], y_hist: list[Array]) -> Array:
    """-H g with the L-BFGS inverse-Hessian estimate from the stored pairs (the reference)."""
    q = g.copy()
    alphas = []
    for s, y in zip(reversed(s_hist), reversed(y_hist), strict=True):
        rho = 1.0 / float(y @ s)
        a = rho * float(s @ q)
        alphas.append((a, rho, s, y))
        q -= a * y
    if s_hist:
        s, y = s_hist[-1], y_hist[-1]
        q *= float(s @ y) / float(y @ y)
    else:
        q *= 1.0 / max(float(np.linalg.norm(g)), 1.0)
    for a, rho, s, y in reversed(alphas):
        b = rho * float(y @ q)
        q += (a - b) * s
    return -q


def warm_up() -> None:
    """Compile `_direction` (or load it from the cache) before it is needed on mission time."""
    one = np.ones(2)
    _direction(np.zeros(2), one, -one, one, np.zeros((1, 2)), np.zeros((1, 2)), 0)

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
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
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
) -> BoxResult:
    """Minimize fun over lower <= x <= upper from x0 (clipped into the box)."""
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    x = np.clip(np.asarray(x0, dtype=float).ravel(), lower, upper)
    f, g = fun(x)
    nfev = 1
    s_hist: list[Array] = []
    y_hist: list[Array] = []
    message = "max_iter"
    nit = 0
    for nit in range(1, max_iter + 1):
        pg = _projected_gradient(x, g, lower, upper)
        if np.max(np.abs(pg), initial=0.0) <= gtol:
            message = "gtol"
            nit -= 1
            break
        free = pg != 0.0
        d = _two_loop(np.where(free, g, 0.0), s_hist, y_hist)
        d[~free] = 0.0
        slope = float(g @ d)
        if slope >= 0.0:
            d = -pg
            slope = float(g @ d)
            s_hist.clear()
            y_hist.clear()
        step = 1.0
        accepted = False
        for _ in range(max_backtracks):
            x_new = np.clip(x + step * d, lower, upper)
            f_new, g_new = fun(x_new)
            nfev += 1
            if f_new <= f + 1e-4 * float(g @ (x_new - x)) and f_new <= f:
                accepted = True
                break
            step *= 0.5
        if not accepted:
            message = "line search failed"
            break
        s = x_new - x
        y = g_new - g
        if float(s @ y) > 1e-12 * float(y @ y):
            s_hist.append(s)
            y_hist.append(y)
            if len(s_hist) > memory:
                s_hist.pop(0)
                y_hist.pop(0)
        decrease = f - f_new
        x, f, g = x_new, f_new, g_new
        if decrease <= ftol * max(abs(f), 1.0):
            message = "ftol"
            break
    return BoxResult(x=x, fun=float(f), nit=nit, nfev=nfev, message=message)


def _two_loop(g: Array, s_hist: list[Array], y_hist: list[Array]) -> Array:
    """-H g with the L-BFGS inverse-Hessian estimate from the stored pairs."""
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

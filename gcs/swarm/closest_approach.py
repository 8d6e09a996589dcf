"""Exact closest approach of two agents whose relative motion is quadratic in time.

Under piecewise-constant accelerations (the RHC's plans, a vehicle braking at a constant
deceleration) the relative position over one piece is r(t) = r + v t + a t^2 / 2, t in
[0, h], so min |r(t)|^2 is a quartic's minimum on an interval: no sampling can step over a
pass. Used by the RHC cost's continuous-time barrier (gcs/swarm/flocking/cost.py) and by the
simulator's feasible-spawn rule (vehicles_sim/spawn.py).

Method: with u = t / h, f(u) = |R + V u + A u^2|^2 and g = f'/2 a cubic; the roots of g'
(a quadratic) split [0, 1] into at most three pieces on which g is monotone, and each piece
where g rises through zero holds one local minimum, found by Newton's method kept inside the
bracket (bisection when a step leaves it). The minimum is the least of those and the two
ends. Vectorized over any leading shape; `gcs.swarm.flocking.kernels` has the same
algorithm compiled, and the tests hold the two to each other.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

NEWTON_ITERATIONS = 40
CONVERGED_U = 1e-15  # in units of the interval: Newton has converged to rounding


def _dot(x: Array, y: Array) -> Array:
    return np.sum(x * y, axis=-1)


def closest_approach(r: Array, v: Array, a: Array, h: Array | float) -> tuple[Array, Array]:
    """(min over t in [0, h] of |r + v t + a t^2 / 2|^2, the t where it is reached).

    r, v, a: (..., D) relative position, velocity and (constant) acceleration; h: (...) or a
    scalar, >= 0. Ties go to the earliest candidate. The minimum's gradient, by the envelope
    theorem, is 2 p (d/dr), 2 p t (d/dv), p t^2 (d/da) with p = r(t*): exact wherever the
    minimizer is unique.
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    a = np.asarray(a, dtype=float)
    h = np.broadcast_to(np.asarray(h, dtype=float), r.shape[:-1])
    big_r = r
    big_v = v * h[..., None]
    big_a = 0.5 * a * (h * h)[..., None]
    aa, av, vv = _dot(big_a, big_a), _dot(big_a, big_v), _dot(big_v, big_v)
    ar, rv, rr = _dot(big_a, big_r), _dot(big_r, big_v), _dot(big_r, big_r)
    c3, c2, c1, c0 = 2.0 * aa, 3.0 * av, vv + 2.0 * ar, rv  # g(u) = c3 u^3 + ... + c0

    def g(u: Array) -> Array:
        return ((c3 * u + c2) * u + c1) * u + c0

    def dg(u: Array) -> Array:
        return (3.0 * c3 * u + 2.0 * c2) * u + c1

    def f(u: Array) -> Array:
        return (((aa * u + 2.0 * av) * u + (vv + 2.0 * ar)) * u + 2.0 * rv) * u + rr

    # Breakpoints: the roots of g' = 3 c3 u^2 + 2 c2 u + c1 inside (0, 1).
    qa, qb = 3.0 * c3, 2.0 * c2
    disc = qb * qb - 4.0 * qa * c1
    real = (qa > 0.0) & (disc > 0.0)
    q = -0.5 * (qb + np.copysign(np.sqrt(np.where(real, disc, 0.0)), qb))
    safe_q = np.where(real & (q != 0.0), q, 1.0)
    r1 = np.where(real, q / np.where(real, qa, 1.0), 0.0)
    r2 = np.where(real & (q != 0.0), c1 / safe_q, 0.0)
    b1 = np.clip(np.minimum(r1, r2), 0.0, 1.0)
    b2 = np.clip(np.maximum(r1, r2), 0.0, 1.0)
    lo = np.stack([np.zeros_like(b1), b1, b2])
    hi = np.stack([b1, b2, np.ones_like(b2)])
    g_lo, g_hi = g(lo), g(hi)
    rising = (g_lo < 0.0) & (g_hi > 0.0)
    span = np.where(rising, g_hi - g_lo, 1.0)
    u = np.where(rising, lo - g_lo * (hi - lo) / span, lo)
    for _ in range(NEWTON_ITERATIONS):
        gu = g(u)
        lo = np.where(gu < 0.0, u, lo)
        hi = np.where(gu > 0.0, u, hi)
        slope = dg(u)
        step = np.where(slope > 0.0, gu / np.where(slope > 0.0, slope, 1.0), np.inf)
        nxt = u - step
        inside = (nxt >= lo) & (nxt <= hi)
        new_u = np.where(rising, np.where(inside, nxt, 0.5 * (lo + hi)), u)
        moved = np.max(np.abs(new_u - u), initial=0.0)
        u = new_u
        if moved <= CONVERGED_U:
            break
    cand_u = np.concatenate([np.zeros((1, *b1.shape)), u, np.ones((1, *b1.shape))])
    cand_f = f(cand_u)
    cand_f[1:4] = np.where(rising, cand_f[1:4], np.inf)
    best = np.argmin(cand_f, axis=0)
    u_star = np.take_along_axis(cand_u, best[None], axis=0)[0]
    p = big_r + big_v * u_star[..., None] + big_a * (u_star * u_star)[..., None]
    return _dot(p, p), u_star * h

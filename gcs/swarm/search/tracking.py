"""Pure pursuit of a sweep route over the horizon, compiled (the guidance's per-decision seed).

One function over the route's arrays, compiled with numba: the rollout takes 4 substeps per
track step, each a projection onto a short window of the route and a carrot lookup, which in
plain Python cost about as much as the whole compiled DE. `rollout.py_func` is the same code
run by the interpreter (the tests compare the two). Route lookups mirror Route.at1/project1.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True, nogil=True)
def _at(sm: Array, pn: Array, pe: Array, hd: Array, s: float) -> tuple[float, float, float]:
    """Route.at1: position and heading at arc length s (clamped), linear between samples."""
    last = len(sm) - 1
    s = min(max(s, 0.0), sm[last])
    k = min(max(int(np.searchsorted(sm, s)) - 1, 0), last - 1)
    seg = sm[k + 1] - sm[k]
    t = (s - sm[k]) / seg if seg > 0 else 0.0
    dpsi = (hd[k + 1] - hd[k] + math.pi) % (2.0 * math.pi) - math.pi
    return pn[k] + t * (pn[k + 1] - pn[k]), pe[k] + t * (pe[k + 1] - pe[k]), hd[k] + t * dpsi


@njit(cache=True, nogil=True)
def project_route(
    sm: Array, pn: Array, pe: Array, n_m: float, e_m: float, lo_s: float, hi_s: float
) -> float:
    """Arc length of the route sample nearest to (n, e) within [lo_s, hi_s] (Route.project1)."""
    last = len(sm) - 1
    lo = int(np.searchsorted(sm, max(0.0, lo_s)))
    hi = int(np.searchsorted(sm, min(sm[last], hi_s), side="right"))
    if hi <= lo:
        return min(max(lo_s, 0.0), sm[last])
    best, arg = math.inf, lo
    for k in range(lo, hi):
        dn, de = pn[k] - n_m, pe[k] - e_m
        d2 = dn * dn + de * de
        if d2 < best:
            best, arg = d2, k
    return sm[arg]


@njit(cache=True, nogil=True)
def _chord(psi: float, dpsi: float, length: float) -> tuple[float, float]:
    half = 0.5 * dpsi
    chord = length * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
    return chord * math.cos(psi + half), chord * math.sin(psi + half)


@njit(cache=True, nogil=True)
def rollout(
    sm: Array,
    pn: Array,
    pe: Array,
    hd: Array,
    s0: float,
    n0: float,
    e0: float,
    psi0: float,
    step_m: float,
    horizon: int,
    dpsi_max: float,
    substeps: int,
    look_m: float,
) -> tuple[Array, Array]:
    """Track points (p, 2) and turns u (p,) of pure pursuit from (n0, e0, psi0); see
    sweep.tracking_seed for what it is for."""
    refs = np.zeros((horizon, 2))
    u = np.zeros(horizon)
    pn_, pe_, psi, s = n0, e0, psi0, s0
    h = step_m / substeps
    lim = dpsi_max / substeps
    for n in range(horizon):
        start_n, start_e, start_psi, turn = pn_, pe_, psi, 0.0
        for _ in range(substeps):
            s = project_route(sm, pn, pe, pn_, pe_, s - h, s + 2.0 * h)
            cn, ce, _h = _at(sm, pn, pe, hd, s + look_m)
            alpha = (math.atan2(ce - pe_, cn - pn_) - psi + math.pi) % (2.0 * math.pi) - math.pi
            # pure pursuit: curvature 2 sin(alpha) / lookahead, flown for one substep
            dpsi = min(max(2.0 * math.sin(alpha) * h / look_m, -lim), lim)
            dn, de = _chord(psi, dpsi, h)
            pn_, pe_ = pn_ + dn, pe_ + de
            psi += dpsi
            turn += dpsi
            s += h
        u[n] = min(max(turn / dpsi_max, -1.0), 1.0)
        dn, de = _chord(start_psi, u[n] * dpsi_max, step_m)
        pn_, pe_ = start_n + dn, start_e + de
        psi = start_psi + u[n] * dpsi_max
        refs[n, 0], refs[n, 1] = pn_, pe_
    return refs, u


def warm_up() -> None:
    """Compile (or load from numba's cache) on a two-sample route."""
    sm = np.array([0.0, 100.0])
    pts = np.array([0.0, 100.0])
    rollout(sm, pts, np.zeros(2), np.zeros(2), 0.0, 0.0, 0.0, 0.0, 50.0, 1, 0.1, 2, 50.0)

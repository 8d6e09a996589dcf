"""The RHC cost J(U) and its gradient compiled with numba: one pass per plan, no temporaries.

The numpy implementation in cost.py is the reference (it reads like the equations); this is
the same arithmetic written as loops so that a small problem is not dominated by the
overhead of ~60 numpy calls per evaluation and a large one makes no (P, 2S, E, 2)
temporaries. The tests hold the two equal on random problems. Compiled once per machine
(`cache=True`) and loaded when the planner starts (`warm_up`), never on mission time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]

# Indices into the parameter vector (HorizonCost builds it from CostWeights/PotentialParams).
C1, C2, CONS_W, CONS_SCALE, FPOS_SCALE, FVEL_SCALE, CENT_W, EFFORT_W = range(8)
SPEED_W, ACCEL_W, BARRIER_W, SAFETY, CONTINUOUS, ACCEL_MAX, SPEED_MAX, DT = range(8, 16)
EPS, POT_A, POT_B, POT_C, D_SIGMA, R_SIGMA, POT_H, G_AT_D = range(16, 24)
TABLE_Z0, TABLE_STEP, TABLE_N = range(24, 27)
N_PARAMS = 27
NONE = -1.0  # a smoothing scale of None (|e|^2 / 2)
NEWTON_ITERATIONS = 40
CONVERGED_U = 1e-15


@njit(cache=True)
def _smooth(e0: float, e1: float, scale: float) -> tuple[float, float, float]:
    sq = e0 * e0 + e1 * e1
    if scale < 0.0:
        return 0.5 * sq, e0, e1
    root = math.sqrt(scale * scale + sq)
    f = scale / root
    return scale * (root - scale), f * e0, f * e1


@njit(cache=True)
def _barrier(dist: float, safety: float) -> tuple[float, float]:
    """(safety/r - 1)^2 below safety and its derivative in r (as potentials.barrier)."""
    r = max(dist, 1e-6)
    x = max(safety / r - 1.0, 0.0)
    return x * x, -2.0 * x * safety / (r * r)


@njit(cache=True)
def _profile(z: float, prm: Array, table: Array) -> tuple[float, float, float, float]:
    """psi_alpha, phi_alpha, a_ij, d a_ij / dz (PotentialParams.pair_profile)."""
    a, b, c = prm[POT_A], prm[POT_B], prm[POT_C]
    s = z - prm[D_SIGMA] + c
    root = math.sqrt(1.0 + s * s)
    psi = 0.5 * ((a + b) * root + (a - b) * (s - c)) - prm[G_AT_D]
    ph = 0.5 * ((a + b) * s / root + (a - b))
    adj, dadj = 1.0, 0.0
    h, r_sigma = prm[POT_H], prm[R_SIGMA]
    if z > h * r_sigma:
        k = math.pi / (1.0 - h)
        arg = k * (min(z / r_sigma, 1.0) - h)
        rho = 0.5 * (1.0 + math.cos(arg))
        adj = rho
        dadj = -0.5 * k * math.sin(arg) / r_sigma
        ph = rho * ph
        u = min((z - prm[TABLE_Z0]) / prm[TABLE_STEP], prm[TABLE_N])
        kk = int(u)
        t = u - kk
        psi = (table[kk, 0] + t * (table[kk, 1] + t * (table[kk, 2] + t * table[kk, 3]))) - prm[
            G_AT_D
        ]
    return psi, ph, adj, dadj


@njit(cache=True)
def closest_approach_2d(
    r0: float, r1: float, v0: float, v1: float, a0: float, a1: float, h: float
) -> tuple[float, float]:
    """gcs.swarm.closest_approach for one 2-D pair: (min |r(t)|^2, t*) on [0, h]."""
    bv0, bv1 = v0 * h, v1 * h
    ba0, ba1 = 0.5 * a0 * h * h, 0.5 * a1 * h * h
    aa = ba0 * ba0 + ba1 * ba1
    av = ba0 * bv0 + ba1 * bv1
    vv = bv0 * bv0 + bv1 * bv1
    ar = ba0 * r0 + ba1 * r1
    rv = r0 * bv0 + r1 * bv1
    rr = r0 * r0 + r1 * r1
    c3, c2, c1, c0 = 2.0 * aa, 3.0 * av, vv + 2.0 * ar, rv
    qa, qb = 3.0 * c3, 2.0 * c2
    disc = qb * qb - 4.0 * qa * c1
    b1, b2 = 0.0, 0.0
    if qa > 0.0 and disc > 0.0:
        q = -0.5 * (qb + math.copysign(math.sqrt(disc), qb))
        x1 = q / qa
        x2 = c1 / q if q != 0.0 else 0.0
        b1 = min(max(min(x1, x2), 0.0), 1.0)
        b2 = min(max(max(x1, x2), 0.0), 1.0)
    best_u = 0.0
    best_f = rr
    for piece in range(3):
        lo = 0.0 if piece == 0 else (b1 if piece == 1 else b2)
        hi = b1 if piece == 0 else (b2 if piece == 1 else 1.0)
        g_lo = ((c3 * lo + c2) * lo + c1) * lo + c0
        g_hi = ((c3 * hi + c2) * hi + c1) * hi + c0
        if not (g_lo < 0.0 and g_hi > 0.0):
            continue
        u = lo - g_lo * (hi - lo) / (g_hi - g_lo)
        for _ in range(NEWTON_ITERATIONS):
            gu = ((c3 * u + c2) * u + c1) * u + c0
            if gu < 0.0:
                lo = u
            if gu > 0.0:
                hi = u
            slope = (3.0 * c3 * u + 2.0 * c2) * u + c1
            nxt = u - gu / slope if slope > 0.0 else -math.inf
            new_u = nxt if (nxt >= lo and nxt <= hi) else 0.5 * (lo + hi)
            moved = abs(new_u - u)
            u = new_u
            if moved <= CONVERGED_U:
                break
        fu = (((aa * u + 2.0 * av) * u + (vv + 2.0 * ar)) * u + 2.0 * rv) * u + rr
        if fu < best_f:
            best_f, best_u = fu, u
    f_end = aa + 2.0 * av + vv + 2.0 * ar + 2.0 * rv + rr
    if f_end < best_f:
        best_u = 1.0
    p0 = r0 + bv0 * best_u + ba0 * best_u * best_u
    p1 = r1 + bv1 * best_u + ba1 * best_u * best_u
    return p0 * p0 + p1 * p1, best_u * h


@njit(cache=True)
def evaluate(
    acc: Array,
    free: Array,
    gain: Array,
    leader: Array,
    ws: Array,
    pairs: NDArray[np.int64],
    d0: Array,
    prm: Array,
    table: Array,
    spp: int,
    grad: bool,
) -> tuple[Array, Array]:
    """J (P,) and dJ/dU (P, K, N, 2) for plans acc (P, K, N, 2); see HorizonCost."""
    p_count, k_count, n, _ = acc.shape
    rows = free.shape[0]
    s = rows // 2
    e_count = pairs.shape[0]
    total = np.zeros(p_count)
    g_acc = np.zeros(acc.shape)
    x = np.empty((rows, n, 2))
    g_x = np.empty((rows, n, 2))
    dt = prm[DT]
    barrier_on = prm[BARRIER_W] > 0.0 and prm[SAFETY] > 0.0
    continuous = prm[CONTINUOUS] > 0.5
    safety = prm[SAFETY]
    for p in range(p_count):
        # Rollout: x = free + gain @ acc.
        for r in range(rows):
            for a in range(n):
                for c in range(2):
                    v = free[r, a, c]
                    for k in range(k_count):
                        v += gain[r, k] * acc[p, k, a, c]
                    x[r, a, c] = v
                    g_x[r, a, c] = 0.0
        tot = 0.0
        # Follow the leader (positions then velocities).
        for r in range(rows):
            pos_row = r < s
            w = (prm[C1] if pos_row else prm[C2]) * ws[r if pos_row else r - s]
            scale = prm[FPOS_SCALE] if pos_row else prm[FVEL_SCALE]
            for a in range(n):
                q, d_0, d_1 = _smooth(x[r, a, 0] - leader[r, 0], x[r, a, 1] - leader[r, 1], scale)
                tot += w * q
                g_x[r, a, 0] += w * d_0
                g_x[r, a, 1] += w * d_1
        # The centroid follows the leader.
        if prm[CENT_W] > 0.0:
            for r in range(s):
                c0 = 0.0
                c1 = 0.0
                for a in range(n):
                    c0 += x[r, a, 0]
                    c1 += x[r, a, 1]
                e0 = c0 * (1.0 / n) - leader[r, 0]
                e1 = c1 * (1.0 / n) - leader[r, 1]
                wc = prm[CENT_W] * ws[r]
                tot += 0.5 * n * wc * (e0 * e0 + e1 * e1)
                for a in range(n):
                    g_x[r, a, 0] += wc * e0
                    g_x[r, a, 1] += wc * e1
        # Speed bound.
        if prm[SPEED_W] > 0.0:
            vmax = prm[SPEED_MAX]
            for r in range(s, rows):
                for a in range(n):
                    sq = x[r, a, 0] ** 2 + x[r, a, 1] ** 2
                    if sq > vmax * vmax:
                        speed = math.sqrt(sq)
                        over = speed - vmax
                        tot += prm[SPEED_W] * ws[r - s] * over * over
                        f = 2.0 * prm[SPEED_W] * ws[r - s] * over / max(speed, 1e-12)
                        g_x[r, a, 0] += f * x[r, a, 0]
                        g_x[r, a, 1] += f * x[r, a, 1]
        # Pairs: potential, sampled barrier, consensus.
        eps = prm[EPS]
        r_sigma = prm[R_SIGMA]
        last = int(prm[TABLE_N])
        psi_tail = table[last, 0] - prm[G_AT_D]
        for e in range(e_count):
            i, j = pairs[e, 0], pairs[e, 1]
            for r in range(s):
                dp0 = x[r, i, 0] - x[r, j, 0]
                dp1 = x[r, i, 1] - x[r, j, 1]
                sq = dp0 * dp0 + dp1 * dp1
                root = math.sqrt(1.0 + eps * sq)
                z = (root - 1.0) / eps
                if z >= r_sigma and not (barrier_on and not continuous and sq < safety * safety):
                    tot += ws[r] * psi_tail  # out of range: constant, no force, no consensus
                    continue
                psi, ph, adj, dadj = _profile(z, prm, table)
                tot += ws[r] * psi
                coef = ph / root
                if barrier_on and not continuous and sq < safety * safety:
                    dist = math.sqrt(sq)
                    b, db = _barrier(dist, safety)
                    tot += prm[BARRIER_W] * ws[r] * b
                    coef += prm[BARRIER_W] * db / max(dist, 1e-6)
                if prm[CONS_W] > 0.0 and (adj != 0.0 or dadj != 0.0):
                    dv0 = x[s + r, i, 0] - x[s + r, j, 0]
                    dv1 = x[s + r, i, 1] - x[s + r, j, 1]
                    q, dq0, dq1 = _smooth(dv0, dv1, prm[CONS_SCALE])
                    wa = prm[CONS_W] * ws[r] * adj
                    tot += wa * q
                    coef += prm[CONS_W] * q * dadj / root
                    g_x[s + r, i, 0] += wa * dq0
                    g_x[s + r, i, 1] += wa * dq1
                    g_x[s + r, j, 0] -= wa * dq0
                    g_x[s + r, j, 1] -= wa * dq1
                f = ws[r] * coef
                g_x[r, i, 0] += f * dp0
                g_x[r, i, 1] += f * dp1
                g_x[r, j, 0] -= f * dp0
                g_x[r, j, 1] -= f * dp1
        # Continuous barrier: each pair's exact closest approach within each block.
        if barrier_on and continuous:
            bw = prm[BARRIER_W]
            for e in range(e_count):
                i, j = pairs[e, 0], pairs[e, 1]
                for k in range(k_count):
                    if k == 0:
                        r0, r1, v0, v1 = d0[0, e, 0], d0[0, e, 1], d0[1, e, 0], d0[1, e, 1]
                    else:
                        row = k * spp - 1
                        r0 = x[row, i, 0] - x[row, j, 0]
                        r1 = x[row, i, 1] - x[row, j, 1]
                        v0 = x[s + row, i, 0] - x[s + row, j, 0]
                        v1 = x[s + row, i, 1] - x[s + row, j, 1]
                    a0 = acc[p, k, i, 0] - acc[p, k, j, 0]
                    a1 = acc[p, k, i, 1] - acc[p, k, j, 1]
                    reach = (
                        math.sqrt(r0 * r0 + r1 * r1)
                        - math.sqrt(v0 * v0 + v1 * v1) * dt
                        - 0.5 * dt * dt * math.sqrt(a0 * a0 + a1 * a1)
                    )
                    if reach >= safety:
                        continue
                    msq, t = closest_approach_2d(r0, r1, v0, v1, a0, a1, dt)
                    dist = math.sqrt(msq)
                    b, db = _barrier(dist, safety)
                    tot += bw * dt * b
                    if not grad or b == 0.0:
                        continue
                    dbdm = bw * dt * db / (2.0 * max(dist, 1e-6))
                    q0 = r0 + v0 * t + 0.5 * a0 * t * t
                    q1 = r1 + v1 * t + 0.5 * a1 * t * t
                    gr0, gr1 = 2.0 * dbdm * q0, 2.0 * dbdm * q1
                    if k > 0:
                        row = k * spp - 1
                        g_x[row, i, 0] += gr0
                        g_x[row, i, 1] += gr1
                        g_x[row, j, 0] -= gr0
                        g_x[row, j, 1] -= gr1
                        g_x[s + row, i, 0] += gr0 * t
                        g_x[s + row, i, 1] += gr1 * t
                        g_x[s + row, j, 0] -= gr0 * t
                        g_x[s + row, j, 1] -= gr1 * t
                    ht = 0.5 * t * t
                    g_acc[p, k, i, 0] += gr0 * ht
                    g_acc[p, k, i, 1] += gr1 * ht
                    g_acc[p, k, j, 0] -= gr0 * ht
                    g_acc[p, k, j, 1] -= gr1 * ht
        # Effort and the acceleration-norm bound, per block of dt.
        amax = prm[ACCEL_MAX]
        for k in range(k_count):
            for a in range(n):
                u0, u1 = acc[p, k, a, 0], acc[p, k, a, 1]
                sq = u0 * u0 + u1 * u1
                tot += 0.5 * prm[EFFORT_W] * dt * sq
                g0 = prm[EFFORT_W] * dt * u0
                g1 = prm[EFFORT_W] * dt * u1
                if prm[ACCEL_W] > 0.0 and sq > amax * amax:
                    norm = math.sqrt(sq)
                    over = norm - amax
                    tot += prm[ACCEL_W] * dt * over * over
                    f = 2.0 * prm[ACCEL_W] * dt * over / max(norm, 1e-12)
                    g0 += f * u0
                    g1 += f * u1
                if grad:
                    # pullback of the state gradient through the gains, plus the direct terms
                    for c in range(2):
                        v = g0 if c == 0 else g1
                        for r in range(rows):
                            v += gain[r, k] * g_x[r, a, c]
                        g_acc[p, k, a, c] += v
        total[p] = tot
    return total, g_acc


def warm_up() -> None:
    """Compile (or load from the cache) before the first control step."""
    acc = np.zeros((1, 1, 2, 2))
    free = np.zeros((2, 2, 2))
    free[:, 1, 0] = 5.0
    prm = np.zeros(N_PARAMS)
    prm[[EPS, POT_A, POT_B, R_SIGMA, POT_H, TABLE_STEP, TABLE_N, DT]] = [
        0.1, 1.0, 1.0, 10.0, 0.5, 1.0, 1.0, 1.0,
    ]  # fmt: skip
    prm[[BARRIER_W, SAFETY, CONTINUOUS, CONS_W]] = [1.0, 10.0, 1.0, 1.0]
    prm[[FPOS_SCALE, FVEL_SCALE, CONS_SCALE]] = NONE
    evaluate(
        acc, free, np.ones((2, 1)), np.zeros((2, 2)), np.ones(1),
        np.array([[0, 1]], dtype=np.int64), np.zeros((2, 1, 2)), prm, np.zeros((2, 4)), 1, True,
    )  # fmt: skip

"""The RHC cost's pair list (which pairs may interact within the horizon) and its incidence.

Pairwise terms run over a pruned candidate-pair list so the cost is near-linear in N.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

KDTREE_MIN_AGENTS = 48
_MAX_SNAPSHOTS = 8


def candidate_pairs(
    pos_ne_m: Array, vel_ne_m_s: Array, range_m: float, margin_m: float, horizon_s: float
) -> IntArray:
    """Pairs (E, 2), i < j, sorted, whose constant-velocity motion comes within range + margin
    at some instant of [0, horizon_s].

    The closest approach of straight-line motion is exact (a pair crossing between two
    snapshots is kept); the margin covers what the plan's accelerations add, and the list is
    rebuilt every period. Above a few dozen agents KD-trees at a few instants of the horizon
    find a superset (see below) before the exact test, so the list stays O(N).
    """
    n = len(pos_ne_m)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    radius = range_m + margin_m
    if n < KDTREE_MIN_AGENTS:
        i, j = np.triu_indices(n, k=1)
    else:
        # Split the horizon into m pieces; a pair within `radius` somewhere in a piece is
        # within radius + (relative speed) x (half the piece) at its middle, and the relative
        # speed is at most twice the largest deviation from the mean velocity.
        spread = float(np.max(np.linalg.norm(vel_ne_m_s - vel_ne_m_s.mean(axis=0), axis=-1)))
        m = int(np.clip(np.ceil(2.0 * spread * horizon_s / radius), 1, _MAX_SNAPSHOTS))
        piece = horizon_s / m
        keys = []
        for k in range(m):
            tree = cKDTree(pos_ne_m + vel_ne_m_s * (k + 0.5) * piece)
            found = tree.query_pairs(radius + spread * piece, output_type="ndarray")
            keys.append(found[:, 0].astype(np.int64) * n + found[:, 1])
        code = np.unique(np.concatenate(keys))
        if len(code) == 0:
            return np.zeros((0, 2), dtype=np.int64)
        i, j = code // n, code % n
    d = pos_ne_m[i] - pos_ne_m[j]
    w = vel_ne_m_s[i] - vel_ne_m_s[j]
    ww = np.sum(w * w, axis=-1)
    t = np.clip(-np.sum(d * w, axis=-1) / np.maximum(ww, 1e-300), 0.0, horizon_s)
    c = d + w * t[:, None]
    keep = np.sum(c * c, axis=-1) <= radius * radius
    out = np.stack([i[keep], j[keep]], axis=-1).astype(np.int64)
    return out[np.lexsort((out[:, 1], out[:, 0]))]


class PairIncidence:
    """Pair gradients (P, R, E, 2) -> agent gradients (P, R, N, 2): +g at i, -g at j."""

    def __init__(self, pairs: IntArray, n: int) -> None:
        e = len(pairs)
        self.n = n
        self.dense = n * e <= 40_000
        if self.dense:
            mat = np.zeros((n, e))
            mat[pairs[:, 0], np.arange(e)] = 1.0
            mat[pairs[:, 1], np.arange(e)] = -1.0
            self.mat = mat
        else:
            from scipy.sparse import csr_matrix

            rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
            cols = np.concatenate([np.arange(e), np.arange(e)])
            vals = np.concatenate([np.ones(e), -np.ones(e)])
            self.mat = csr_matrix((vals, (rows, cols)), shape=(n, e))

    def scatter(self, g_pair: Array) -> Array:
        """Sum each pair's gradient into its two agents."""
        p, r, e, _ = g_pair.shape
        if self.dense:
            return self.mat @ g_pair
        flat = np.moveaxis(g_pair, 2, 0).reshape(e, -1)
        out = self.mat @ flat
        return np.moveaxis(out.reshape(self.n, p, r, 2), 0, 2)

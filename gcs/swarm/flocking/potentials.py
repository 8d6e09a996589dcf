"""Olfati-Saber flocking machinery (chapter 6.2.2, eqs. 6.8-6.19), vectorized numpy.

Every function takes arrays of any leading shape; vectors have the coordinate on the last axis.

Errata (README, where the chapter is wrong or silent):
- 6.11 with xi = 0 is 0/0: the sigma-norm needs epsilon > 0 (Olfati-Saber 2006 uses 0.1).
- 6.14 mixes a Euclidean distance with a sigma-norm and says "when ||r_i - r_j|| >= R": we use
  phi_alpha(z) = rho_h(z / r_alpha) phi(z - d_alpha), z the sigma-norm distance, r_alpha =
  ||R||_sigma, d_alpha = ||d||_sigma, which is nonzero only inside the range.
- psi_alpha (6.16) is finite at contact and its gradient vanishes there, so agents can pass
  through each other: the cost adds `barrier` below a safety distance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from gcs.config.flocking import FlockingConfig

Array = NDArray[np.float64]

_HERMITE_INTERVALS = 512
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


def sigma_norm(z: Array, epsilon: float) -> Array:
    """||z||_sigma = (sqrt(1 + eps ||z||^2) - 1) / eps (6.11): smooth everywhere, unlike ||z||."""
    sq = np.sum(np.square(z), axis=-1)
    return (np.sqrt(1.0 + epsilon * sq) - 1.0) / epsilon


def sigma_norm_scalar(r: Array | float, epsilon: float) -> Array:
    """The sigma-norm of a Euclidean length r (>= 0)."""
    r = np.asarray(r, dtype=float)
    return (np.sqrt(1.0 + epsilon * r * r) - 1.0) / epsilon


def sigma_grad(z: Array, epsilon: float) -> Array:
    """sigma_eps(z) = z / sqrt(1 + eps ||z||^2) (6.12): the gradient of the sigma-norm."""
    sq = np.sum(np.square(z), axis=-1, keepdims=True)
    return z / np.sqrt(1.0 + epsilon * sq)


def sigma_1(x: Array) -> Array:
    """sigma_1(x) = x / sqrt(1 + x^2), elementwise."""
    return x / np.sqrt(1.0 + x * x)


def sigma_1_vec(z: Array) -> Array:
    """Vector sigma_1(z) = z / sqrt(1 + ||z||^2): bounded by 1 (navigational feedback)."""
    sq = np.sum(np.square(z), axis=-1, keepdims=True)
    return z / np.sqrt(1.0 + sq)


def bump(x: Array, h: float) -> Array:
    """rho_h (6.15): 1 on [0, h), a cosine fall to 0 on [h, 1], 0 beyond. C1 at h and 1."""
    x = np.asarray(x, dtype=float)
    mid = 0.5 * (1.0 + np.cos(np.pi * (x - h) / (1.0 - h)))
    return np.where(x < h, 1.0, np.where(x <= 1.0, mid, 0.0)) * (x >= 0.0)


def bump_derivative(x: Array, h: float) -> Array:
    """d rho_h / dx."""
    x = np.asarray(x, dtype=float)
    k = np.pi / (1.0 - h)
    mid = -0.5 * k * np.sin(k * (x - h))
    return np.where((x >= h) & (x <= 1.0), mid, 0.0)


def phi(s: Array, a: float, b: float) -> Array:
    """Uneven sigmoid phi(s) = ((a+b) sigma_1(s+c) + (a-b)) / 2 with phi(0) = 0 (6.14)."""
    c = abs(a - b) / np.sqrt(4.0 * a * b)
    return 0.5 * ((a + b) * sigma_1(s + c) + (a - b))


def _phi_antiderivative(s: Array, a: float, b: float) -> Array:
    """Phi(s) with Phi' = phi: ((a+b) sqrt(1 + (s+c)^2) + (a-b) s) / 2."""
    c = abs(a - b) / np.sqrt(4.0 * a * b)
    return 0.5 * ((a + b) * np.sqrt(1.0 + (s + c) ** 2) + (a - b) * s)


@dataclass(frozen=True)
class PotentialParams:
    """Constants of the pairwise potential, in sigma-norm units where named *_sigma.

    `psi_alpha` uses the closed form where rho_h = 1 and a cubic Hermite table (values by
    16-point Gauss-Legendre, slopes = phi_alpha exactly) on the bump's fall, so its derivative
    matches `phi_alpha` to ~1e-10.
    """

    d_m: float
    range_m: float
    epsilon: float
    a: float
    b: float
    h: float
    d_sigma: float = field(init=False)
    r_sigma: float = field(init=False)
    _table_z: Array = field(init=False, repr=False)
    _table_g: Array = field(init=False, repr=False)
    _table_dg: Array = field(init=False, repr=False)
    _table_poly: Array = field(init=False, repr=False)
    _g_at_d: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("d_m", "range_m", "epsilon", "a", "b"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"PotentialParams.{name} must be > 0, got {getattr(self, name)}")
        if not 0.0 < self.h < 1.0:
            raise ValueError(f"PotentialParams.h must be in (0, 1), got {self.h}")
        if self.b < self.a:
            raise ValueError(f"PotentialParams needs b >= a, got a={self.a}, b={self.b}")
        if self.range_m <= self.d_m:
            raise ValueError(
                f"PotentialParams.range_m ({self.range_m}) must exceed d_m ({self.d_m})"
            )
        d_sigma = float(sigma_norm_scalar(self.d_m, self.epsilon))
        r_sigma = float(sigma_norm_scalar(self.range_m, self.epsilon))
        object.__setattr__(self, "d_sigma", d_sigma)
        object.__setattr__(self, "r_sigma", r_sigma)
        z_h = self.h * r_sigma
        zs = np.linspace(z_h, r_sigma, _HERMITE_INTERVALS + 1)
        # Cumulative integral of phi_alpha over each interval by Gauss-Legendre.
        lo, hi = zs[:-1], zs[1:]
        half = 0.5 * (hi - lo)
        nodes = 0.5 * (hi + lo)[:, None] + half[:, None] * _GL_NODES[None, :]
        pieces = half * np.sum(_GL_WEIGHTS[None, :] * self._phi_alpha_raw(nodes), axis=1)
        g_h = float(_phi_antiderivative(z_h - d_sigma, self.a, self.b))
        g = g_h + np.concatenate(([0.0], np.cumsum(pieces)))
        object.__setattr__(self, "_table_z", zs)
        object.__setattr__(self, "_table_g", g)
        dg = self._phi_alpha_raw(zs)
        object.__setattr__(self, "_table_dg", dg)
        h_step = zs[1] - zs[0]
        g0, g1 = g[:-1], g[1:]
        m0, m1 = h_step * dg[:-1], h_step * dg[1:]
        # Hermite cubic per interval as c0 + c1 t + c2 t^2 + c3 t^3, t in [0, 1].
        poly = np.stack([g0, m0, 3 * (g1 - g0) - 2 * m0 - m1, 2 * (g0 - g1) + m0 + m1], axis=1)
        object.__setattr__(self, "_table_poly", np.vstack([poly, [g[-1], 0.0, 0.0, 0.0]]))
        object.__setattr__(self, "_g_at_d", float(self._antiderivative(np.array(d_sigma))))

    @classmethod
    def from_config(cls, cfg: FlockingConfig) -> PotentialParams:
        """The potential of a flocking scenario."""
        return cls(d_m=cfg.d_m, range_m=cfg.range_m, epsilon=cfg.epsilon, a=cfg.a, b=cfg.b, h=cfg.h)

    def _phi_alpha_raw(self, z: Array) -> Array:
        return bump(z / self.r_sigma, self.h) * phi(z - self.d_sigma, self.a, self.b)

    def _antiderivative(self, z: Array) -> Array:
        """G(z) with G' = phi_alpha; G is defined up to a constant (psi subtracts G(d))."""
        z = np.asarray(z, dtype=float)
        z_h = self.h * self.r_sigma
        closed = _phi_antiderivative(np.minimum(z, z_h) - self.d_sigma, self.a, self.b)
        zt = self._table_z
        step = zt[1] - zt[0]
        zc = np.clip(z, zt[0], zt[-1])
        k = np.minimum(((zc - zt[0]) / step).astype(np.int64), len(zt) - 2)
        t = (zc - zt[k]) / step
        t2, t3 = t * t, t * t * t
        g = self._table_g
        dg = self._table_dg
        herm = (
            (2 * t3 - 3 * t2 + 1) * g[k]
            + (t3 - 2 * t2 + t) * step * dg[k]
            + (-2 * t3 + 3 * t2) * g[k + 1]
            + (t3 - t2) * step * dg[k + 1]
        )
        return np.where(z <= z_h, closed, herm)

    def phi_alpha(self, z: Array) -> Array:
        """phi_alpha(z) = rho_h(z / r_alpha) phi(z - d_alpha): the pairwise action (6.14)."""
        return self._phi_alpha_raw(np.asarray(z, dtype=float))

    def psi_alpha(self, z: Array) -> Array:
        """psi_alpha(z) = integral from d_alpha to z of phi_alpha (6.16); minimum 0 at d_alpha."""
        return self._antiderivative(z) - self._g_at_d

    def pair_profile(self, z: Array) -> tuple[Array, Array, Array, Array]:
        """psi_alpha, phi_alpha, a_ij and d a_ij / dz at once (the cost's hot path).

        The closed form holds wherever rho_h = 1; only pairs on the bump's fall take the
        table and the cosine, and the bump is computed once for both phi_alpha and a_ij.
        """
        z = np.asarray(z, dtype=float)
        a, b = self.a, self.b
        c = abs(a - b) / np.sqrt(4.0 * a * b)
        s = z - self.d_sigma + c
        root = np.sqrt(1.0 + s * s)
        psi = 0.5 * ((a + b) * root + (a - b) * (s - c)) - self._g_at_d
        ph = 0.5 * ((a + b) * s / root + (a - b))
        adj = np.ones(z.shape)
        dadj = np.zeros(z.shape)
        band = z > self.h * self.r_sigma
        if band.any():
            zb = z[band]
            k = np.pi / (1.0 - self.h)
            arg = k * (np.minimum(zb / self.r_sigma, 1.0) - self.h)
            rho = 0.5 * (1.0 + np.cos(arg))
            adj[band] = rho
            dadj[band] = -0.5 * k * np.sin(arg) / self.r_sigma
            ph[band] = rho * ph[band]
            psi[band] = self._band_antiderivative(zb) - self._g_at_d
        return psi, ph, adj, dadj

    @property
    def hermite_table(self) -> Array:
        """The band's cubic per interval (rows c0..c3 in t, one constant row past r_alpha)."""
        return self._table_poly

    @property
    def hermite_grid(self) -> tuple[float, float, int]:
        """(first z, interval width, intervals) of the band's table."""
        return (
            float(self._table_z[0]),
            float(self._table_z[1] - self._table_z[0]),
            _HERMITE_INTERVALS,
        )

    @property
    def g_at_d(self) -> float:
        """G(d_alpha): psi_alpha = G - G(d_alpha)."""
        return self._g_at_d

    def _band_antiderivative(self, z: Array) -> Array:
        """G(z) for z > h r_alpha: the Hermite table (constant beyond r_alpha)."""
        z0 = self._table_z[0]
        step = self._table_z[1] - z0
        u = np.minimum((z - z0) / step, float(_HERMITE_INTERVALS))
        k = u.astype(np.int64)
        t = u - k
        c = self._table_poly[k]
        return c[:, 0] + t * (c[:, 1] + t * (c[:, 2] + t * c[:, 3]))

    def adjacency(self, z: Array) -> Array:
        """a_ij = rho_h(z_ij / r_alpha) in [0, 1] (6.19), z the sigma-norm distance."""
        return bump(np.asarray(z, dtype=float) / self.r_sigma, self.h)

    def adjacency_derivative(self, z: Array) -> Array:
        """d a_ij / d z."""
        return bump_derivative(np.asarray(z, dtype=float) / self.r_sigma, self.h) / self.r_sigma


def neighbour_sets(pos_m: Array, range_m: float) -> list[NDArray[np.int64]]:
    """N_i = {j != i : ||r_i - r_j|| <= R} (6.8), for positions (N, dim)."""
    diff = pos_m[:, None, :] - pos_m[None, :, :]
    dist = np.sqrt(np.sum(diff * diff, axis=-1))
    np.fill_diagonal(dist, np.inf)
    return [np.flatnonzero(row <= range_m) for row in dist]


def barrier(dist_m: Array, safety_m: float) -> Array:
    """(safety/r - 1)^2 below the safety distance, 0 above: C1 at safety, infinite at contact."""
    r = np.maximum(np.asarray(dist_m, dtype=float), 1e-6)
    x = np.maximum(safety_m / r - 1.0, 0.0)
    return x * x


def barrier_derivative(dist_m: Array, safety_m: float) -> Array:
    """d barrier / d r."""
    r = np.maximum(np.asarray(dist_m, dtype=float), 1e-6)
    x = np.maximum(safety_m / r - 1.0, 0.0)
    return -2.0 * x * safety_m / (r * r)

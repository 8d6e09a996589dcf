"""Fixed-wing UAV: the 3-DOF point-mass model (6.2) with the drag polar (6.27), vectorized.

State rows are [v, gamma, chi, north, east, down]: airspeed (m/s), flight-path angle (rad, >0
climbs), compass heading from north (rad), local NED position (m; z points down).
Inputs are thrust T (N), load factor n (-) and bank angle mu (rad).

Errata in the chapter, corrected so the units agree: W is a weight in newtons (W = m g; the
chapter's 14,400 "kg" is a mass), and the parasite term of (6.27) carries the air density:
D = 0.5 rho v^2 S CD0 + 2 k n^2 W^2 / (rho v^2 S). With z down, (6.2)'s z_dot = -v sin(gamma)
is the down rate.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from gcs.config.vehicles import G_M_S2, UavAirframe
from gcs.domain.angles import wrap_pi

V, GAMMA, CHI, NORTH, EAST, DOWN = range(6)
_V_FLOOR_M_S = 1.0  # guards the 1/v terms; the autopilot keeps v >= v_min anyway


@dataclass(slots=True)
class UavParams:
    """Per-vehicle airframe and autopilot constants as (N,) arrays, so mixed fleets vectorize.

    Arrays are writable on purpose: the parameter protocol changes one vehicle's entry and the
    next physics step uses it. Angles are radians; `turn_radius_min_m` is NaN where unset.
    """

    mass_kg: np.ndarray
    thrust_max_n: np.ndarray
    wing_area_m2: np.ndarray
    cd0: np.ndarray
    k_induced: np.ndarray
    air_density_kg_m3: np.ndarray
    load_factor_max: np.ndarray
    bank_max_rad: np.ndarray
    flight_path_max_rad: np.ndarray
    v_min_m_s: np.ndarray
    v_max_m_s: np.ndarray
    omega_v_1_s: np.ndarray
    omega_gamma_1_s: np.ndarray
    omega_chi_1_s: np.ndarray
    chi_rate_max_rad_s: np.ndarray
    gamma_rate_max_rad_s: np.ndarray
    turn_radius_min_m: np.ndarray
    cruise_alt_m: np.ndarray
    max_alt_m: np.ndarray
    g_m_s2: float = G_M_S2

    @classmethod
    def from_airframes(cls, airframes: Sequence[UavAirframe]) -> UavParams:
        """One row per airframe (the scenario's airframe repeated for a homogeneous fleet)."""

        def col(get: Callable[[UavAirframe], float | None]) -> np.ndarray:
            return np.array([get(a) for a in airframes], dtype=float)  # None -> NaN

        return cls(
            mass_kg=col(lambda a: a.mass_kg),
            thrust_max_n=col(lambda a: a.thrust_max_n),
            wing_area_m2=col(lambda a: a.wing_area_m2),
            cd0=col(lambda a: a.cd0),
            k_induced=col(lambda a: a.k_induced),
            air_density_kg_m3=col(lambda a: a.air_density_kg_m3),
            load_factor_max=col(lambda a: a.load_factor_max),
            bank_max_rad=col(lambda a: math.radians(a.bank_max_deg)),
            flight_path_max_rad=col(lambda a: math.radians(a.flight_path_max_deg)),
            v_min_m_s=col(lambda a: a.v_min_m_s),
            v_max_m_s=col(lambda a: a.v_max_m_s),
            omega_v_1_s=col(lambda a: a.omega_v_1_s),
            omega_gamma_1_s=col(lambda a: a.omega_gamma_1_s),
            omega_chi_1_s=col(lambda a: a.omega_chi_1_s),
            chi_rate_max_rad_s=col(lambda a: a.chi_rate_max_rad_s),
            gamma_rate_max_rad_s=col(lambda a: a.gamma_rate_max_rad_s),
            turn_radius_min_m=col(
                lambda a: math.nan if a.turn_radius_min_m is None else a.turn_radius_min_m
            ),
            cruise_alt_m=col(lambda a: a.cruise_alt_m),
            max_alt_m=col(lambda a: a.max_alt_m),
        )

    def __len__(self) -> int:
        return int(self.mass_kg.shape[0])

    @property
    def weight_n(self) -> np.ndarray:
        """W = m g in newtons (erratum: the chapter states W in kg)."""
        return self.mass_kg * self.g_m_s2

    def subset(self, index: np.ndarray) -> UavParams:
        """The rows `index` (a view-free copy), e.g. the airborne vehicles only."""
        kwargs = {f.name: getattr(self, f.name)[index] for f in fields(self) if f.name != "g_m_s2"}
        return UavParams(**kwargs, g_m_s2=self.g_m_s2)


def fast_clip(a: np.ndarray | float, lo: np.ndarray | float, hi: np.ndarray | float) -> np.ndarray:
    """np.clip without its Python-level dispatch (a third of a small step's cost in numpy 2)."""
    return np.minimum(np.maximum(a, lo), hi)


def drag_n(v_m_s: np.ndarray, n: np.ndarray, params: UavParams) -> np.ndarray:
    """Drag (6.27) with rho in the parasite term (erratum), W in newtons."""
    v = np.maximum(np.asarray(v_m_s, dtype=float), _V_FLOOR_M_S)
    rho, s = params.air_density_kg_m3, params.wing_area_m2
    w = params.weight_n
    parasite = 0.5 * rho * v * v * s * params.cd0
    induced = 2.0 * params.k_induced * n * n * w * w / (rho * v * v * s)
    return parasite + induced


def clip_inputs(
    thrust_n: np.ndarray, n: np.ndarray, mu_rad: np.ndarray, params: UavParams
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """T in [0, T_max], n in [0, n_max] (no negative-g manoeuvres), |mu| <= bank_max."""
    t = fast_clip(thrust_n, 0.0, params.thrust_max_n)
    nn = fast_clip(n, 0.0, params.load_factor_max)
    mu = fast_clip(mu_rad, -params.bank_max_rad, params.bank_max_rad)
    return t, nn, mu


def uav_derivatives(
    state: np.ndarray, thrust_n: np.ndarray, n: np.ndarray, mu_rad: np.ndarray, params: UavParams
) -> np.ndarray:
    """d(state)/dt of (6.2) for (N, 6) states; inputs are used as given (no clipping)."""
    g = params.g_m_s2
    v = np.maximum(state[:, V], _V_FLOOR_M_S)
    gamma = state[:, GAMMA]
    chi = state[:, CHI]
    cos_g, sin_g = np.cos(gamma), np.sin(gamma)
    cos_g_safe = np.where(np.abs(cos_g) < 1e-6, 1e-6, cos_g)
    d = drag_n(v, n, params)
    out = np.empty_like(state, dtype=float)
    out[:, V] = g * ((thrust_n - d) / params.weight_n - sin_g)
    out[:, GAMMA] = (g / v) * (n * np.cos(mu_rad) - cos_g)
    out[:, CHI] = g * n * np.sin(mu_rad) / (v * cos_g_safe)
    out[:, NORTH] = v * cos_g * np.cos(chi)
    out[:, EAST] = v * cos_g * np.sin(chi)
    out[:, DOWN] = -v * sin_g
    return out


def step_uav(
    state: np.ndarray,
    thrust_n: np.ndarray,
    n: np.ndarray,
    mu_rad: np.ndarray,
    dt_s: float,
    params: UavParams,
    clamp_airspeed: bool = True,
) -> np.ndarray:
    """One RK4 step of (6.2) with inputs clipped to the airframe limits and held over the step.

    With `clamp_airspeed` the airspeed is kept inside [v_min, v_max] afterwards: the point-mass
    model has no stall, and a fixed wing cannot fly slower than v_min (it cannot hover). Heading
    is wrapped to [-pi, pi). Returns a new (N, 6) array. The stages reuse every term that only
    depends on the (constant) inputs: same equations as `uav_derivatives`, fewer numpy calls.
    """
    x = np.asarray(state, dtype=float)
    t, nn, mu = clip_inputs(thrust_n, n, mu_rad, params)
    g = params.g_m_s2
    w = params.weight_n
    rho_s = params.air_density_kg_m3 * params.wing_area_m2
    parasite_k = 0.5 * rho_s * params.cd0 / w  # D/W = parasite_k v^2 + induced_k / v^2
    induced_k = 2.0 * params.k_induced * nn * nn * w / rho_s
    t_w = t / w
    n_cos = nn * np.cos(mu)
    gn_sin = g * nn * np.sin(mu)

    def deriv(v: np.ndarray, gam: np.ndarray, chi: np.ndarray) -> tuple[np.ndarray, ...]:
        v = np.maximum(v, _V_FLOOR_M_S)
        cg, sg = np.cos(gam), np.sin(gam)
        v2 = v * v
        vcg = v * cg
        return (
            g * (t_w - parasite_k * v2 - induced_k / v2 - sg),
            (g / v) * (n_cos - cg),
            gn_sin / np.where(np.abs(vcg) < 1e-6, 1e-6, vcg),
            vcg * np.cos(chi),
            vcg * np.sin(chi),
            -v * sg,
        )

    v0, g0, c0 = x[:, V], x[:, GAMMA], x[:, CHI]
    h = 0.5 * dt_s
    k1 = deriv(v0, g0, c0)
    k2 = deriv(v0 + h * k1[0], g0 + h * k1[1], c0 + h * k1[2])
    k3 = deriv(v0 + h * k2[0], g0 + h * k2[1], c0 + h * k2[2])
    k4 = deriv(v0 + dt_s * k3[0], g0 + dt_s * k3[1], c0 + dt_s * k3[2])
    out = np.empty_like(x)
    sixth = dt_s / 6.0
    for j in range(6):
        out[:, j] = x[:, j] + sixth * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
    if clamp_airspeed:
        out[:, V] = fast_clip(out[:, V], params.v_min_m_s, params.v_max_m_s)
    out[:, CHI] = wrap_pi(out[:, CHI])
    return out

"""The virtual leader (6.2.1): the control center's planned path for the flock.

A path is a list of legs, each holding a speed and a turn rate for a duration, then straight on.
Positions are exact along arcs, so the RHC can predict the leader along its plan (not at
constant velocity) and a 90-degree turn is a leg of 90 / rate seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.flocking import LeaderConfig

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LeaderPath:
    """Piecewise constant-speed, constant-turn-rate path in the local NE plane (metres)."""

    start_ne_m: tuple[float, float]
    starts_s: tuple[float, ...]
    heading0_rad: tuple[float, ...]
    pos0_ne_m: tuple[tuple[float, float], ...]
    speeds_m_s: tuple[float, ...]
    turn_rates_rad_s: tuple[float, ...]

    @classmethod
    def from_config(cls, cfg: LeaderConfig) -> LeaderPath:
        """Integrate the legs once so any time is a closed-form lookup."""
        starts = [0.0]
        headings = [math.radians(cfg.heading_deg)]
        positions = [tuple(float(x) for x in cfg.start_ned_m)]
        speeds: list[float] = []
        rates: list[float] = []
        speed = cfg.speed_m_s
        for leg in cfg.legs:
            speed = leg.speed_m_s if leg.speed_m_s is not None else speed
            rate = math.radians(leg.turn_rate_deg_s)
            speeds.append(speed)
            rates.append(rate)
            p, chi = _advance(positions[-1], headings[-1], speed, rate, leg.duration_s)
            positions.append(p)
            headings.append(chi)
            starts.append(starts[-1] + leg.duration_s)
        speeds.append(speed)
        rates.append(0.0)
        return cls(
            start_ne_m=positions[0],
            starts_s=tuple(starts),
            heading0_rad=tuple(headings),
            pos0_ne_m=tuple(positions),
            speeds_m_s=tuple(speeds),
            turn_rates_rad_s=tuple(rates),
        )

    def state(self, t_s: ArrayLike) -> tuple[Array, Array]:
        """Position (..., 2) and velocity (..., 2) at times t_s (before 0: the start state)."""
        t = np.maximum(np.asarray(t_s, dtype=float), 0.0)
        leg = np.searchsorted(np.asarray(self.starts_s), t, side="right") - 1
        tau = t - np.asarray(self.starts_s)[leg]
        chi0 = np.asarray(self.heading0_rad)[leg]
        p0 = np.asarray(self.pos0_ne_m)[leg]
        v = np.asarray(self.speeds_m_s)[leg]
        w = np.asarray(self.turn_rates_rad_s)[leg]
        chi = chi0 + w * tau
        straight = np.abs(w) < 1e-12
        w_safe = np.where(straight, 1.0, w)
        dn = np.where(straight, v * tau * np.cos(chi0), v / w_safe * (np.sin(chi) - np.sin(chi0)))
        de = np.where(straight, v * tau * np.sin(chi0), v / w_safe * (np.cos(chi0) - np.cos(chi)))
        pos = p0 + np.stack([dn, de], axis=-1)
        vel = np.stack([v * np.cos(chi), v * np.sin(chi)], axis=-1)
        return pos, vel

    def acceleration(self, t_s: ArrayLike) -> Array:
        """Centripetal acceleration (..., 2) of the leader at t_s (feed-forward for plans)."""
        t = np.maximum(np.asarray(t_s, dtype=float), 0.0)
        leg = np.searchsorted(np.asarray(self.starts_s), t, side="right") - 1
        w = np.asarray(self.turn_rates_rad_s)[leg]
        _, vel = self.state(t)
        return np.stack([-w * vel[..., 1], w * vel[..., 0]], axis=-1)


def _advance(
    p: tuple[float, float], chi: float, v: float, w: float, dt: float
) -> tuple[tuple[float, float], float]:
    if abs(w) < 1e-12:
        return (p[0] + v * dt * math.cos(chi), p[1] + v * dt * math.sin(chi)), chi
    chi1 = chi + w * dt
    dn = v / w * (math.sin(chi1) - math.sin(chi))
    de = v / w * (math.cos(chi) - math.cos(chi1))
    return (p[0] + dn, p[1] + de), chi1

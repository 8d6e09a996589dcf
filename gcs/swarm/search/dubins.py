"""Dubins paths: the shortest curve between two poses with curvature at most 1 / R.

Used to join lawnmower lanes (and the leg from a UAV's start to its first lane) with turns a
UAV with minimum turning radius R can fly. The six words (LSL, RSR, LSR, RSL, RLR, LRL) follow
Shkel & Lumelsky (2001); each candidate is integrated and kept only if it reaches the goal, so
a degenerate word can never be returned.

Poses are (north, east, compass heading); internally the classical formulas run in (x = east,
y = north, theta = pi/2 - psi), where a left turn is counter-clockwise in both conventions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.swarm.search.geometry import arc_track

Array = NDArray[np.float64]

_TWO_PI = 2.0 * math.pi


def _mod2pi(a: float) -> float:
    return a - _TWO_PI * math.floor(a / _TWO_PI)


@dataclass(frozen=True)
class DubinsPath:
    """A word of three segments: types ('L', 'S' or 'R') and lengths in metres."""

    start: tuple[float, float, float]
    word: str
    lengths_m: tuple[float, float, float]
    radius_m: float

    @property
    def length_m(self) -> float:
        """Total length."""
        return float(sum(self.lengths_m))

    def segment_turns(self) -> list[tuple[float, float]]:
        """(length_m, heading change) per segment, compass convention (right turn > 0)."""
        sign = {"L": -1.0, "S": 0.0, "R": 1.0}
        return [
            (ln, sign[w] * ln / self.radius_m)
            for w, ln in zip(self.word, self.lengths_m, strict=True)
        ]

    def sample(self, spacing_m: float) -> tuple[Array, Array]:
        """Points (k, 2) and headings (k,) every ~spacing_m, starting at the start pose."""
        pos = np.array(self.start[:2], dtype=float)
        psi = float(self.start[2])
        pts = [pos.copy()]
        hdg = [psi]
        for length, dpsi in self.segment_turns():
            if length <= 1e-9:
                continue
            n = max(1, math.ceil(length / spacing_m))
            tr = arc_track(pos[None], np.array([psi]), np.full((1, n), dpsi / n), length / n)
            pts.extend(tr.points_ne_m[0])
            hdg.extend(tr.headings_rad[0])
            pos = tr.points_ne_m[0, -1].copy()
            psi = float(tr.headings_rad[0, -1])
        return np.asarray(pts), np.asarray(hdg)

    def end_pose(self) -> tuple[float, float, float]:
        """Where the path ends (north, east, heading), in closed form."""
        n, e, psi = self.start
        for length, dpsi in self.segment_turns():
            half = 0.5 * dpsi
            chord = length * (math.sin(half) / half if abs(half) > 1e-12 else 1.0)
            n += chord * math.cos(psi + half)
            e += chord * math.sin(psi + half)
            psi += dpsi
        return (n, e, psi)


def _words(alpha: float, beta: float, d: float) -> dict[str, tuple[float, float, float]]:
    """Normalized (t, p, q) for each feasible word (Shkel & Lumelsky 2001)."""
    sa, sb, ca, cb = math.sin(alpha), math.sin(beta), math.cos(alpha), math.cos(beta)
    cab = math.cos(alpha - beta)
    out: dict[str, tuple[float, float, float]] = {}
    p2 = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
    if p2 >= 0:
        tmp = math.atan2(cb - ca, d + sa - sb)
        out["LSL"] = (_mod2pi(-alpha + tmp), math.sqrt(p2), _mod2pi(beta - tmp))
    p2 = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
    if p2 >= 0:
        tmp = math.atan2(ca - cb, d - sa + sb)
        out["RSR"] = (_mod2pi(alpha - tmp), math.sqrt(p2), _mod2pi(-beta + tmp))
    p2 = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        out["LSR"] = (_mod2pi(-alpha + tmp), p, _mod2pi(-_mod2pi(beta) + tmp))
    p2 = -2 + d * d + 2 * cab - 2 * d * (sa + sb)
    if p2 >= 0:
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        out["RSL"] = (_mod2pi(alpha - tmp), p, _mod2pi(beta - tmp))
    tmp = (6.0 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(alpha - math.atan2(ca - cb, d - sa + sb) + p / 2.0)
        out["RLR"] = (t, p, _mod2pi(alpha - beta - t + p))
    tmp = (6.0 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8.0
    if abs(tmp) <= 1.0:
        p = _mod2pi(_TWO_PI - math.acos(tmp))
        t = _mod2pi(-alpha - math.atan2(ca - cb, d + sa - sb) + p / 2.0)
        out["LRL"] = (t, p, _mod2pi(_mod2pi(beta) - alpha - t + p))
    return out


def dubins_path(
    start: tuple[float, float, float], goal: tuple[float, float, float], radius_m: float
) -> DubinsPath:
    """Shortest Dubins path from start to goal poses (north, east, compass heading)."""
    if radius_m <= 0.0:
        raise ValueError(f"radius_m: must be > 0, got {radius_m}")
    dx = goal[1] - start[1]
    dy = goal[0] - start[0]
    d = math.hypot(dx, dy) / radius_m
    phi = math.atan2(dy, dx)
    th0 = math.pi / 2.0 - start[2]
    th1 = math.pi / 2.0 - goal[2]
    alpha = _mod2pi(th0 - phi)
    beta = _mod2pi(th1 - phi)
    tol = 1e-6 * max(radius_m, 1.0) + 1e-3
    best: DubinsPath | None = None
    for word, (t, p, q) in _words(alpha, beta, d).items():
        cand = DubinsPath(start, word, (t * radius_m, p * radius_m, q * radius_m), radius_m)
        if best is not None and cand.length_m >= best.length_m:
            continue
        end = cand.end_pose()
        err = math.hypot(end[0] - goal[0], end[1] - goal[1])
        herr = abs(math.remainder(end[2] - goal[2], _TWO_PI))
        if err <= tol and herr <= 1e-6:
            best = cand
    if best is None:
        raise ValueError(f"no Dubins path from {start} to {goal} with radius {radius_m}")
    return best

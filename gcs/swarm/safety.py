"""The separation monitor: one rule for "how close did vehicles come" everywhere.

Fed (t_s, UGV positions (N, 2), UAV positions (M, 3), ids) at whatever rate the caller has
(the direct engines: every physics step on truth), it keeps, for the whole run:
- UGVs: the closest pair (distance, time, ids) and, for the safety radius and the contact
  radius, how many times a pair went inside (episodes) and for how long in total
  (pair-seconds);
- UAVs: separation is lost as aviation counts it (horizontal < H_sep AND vertical < V_sep):
  losses and their duration, the closest horizontal distance of a pair not vertically
  separated, the closest vertical distance of a pair not horizontally separated (so a loss
  happened iff either is below its threshold) and the closest 3-D distance.
Minimums are over the samples fed; an episode's start and end are placed between two samples
where the straight line between them crosses the threshold, so durations do not depend much on
the feed rate, but a pass entirely between two samples is not seen: feed at the physics rate.
`summary()` gives flat `safety_*` keys for results.json, `alerts()` the pairs inside now.
Vectorized: dense pair arrays for small fleets, a KD-tree above.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from gcs.config.safety import SafetyConfig

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

DENSE_MAX = 256
UAV_DENSE_MAX = 1024
SAFETY_UGV_KEYS = (
    "safety_ugv_radius_m",
    "safety_ugv_contact_m",
    "safety_ugv_min_distance_m",
    "safety_ugv_min_t_s",
    "safety_ugv_min_ids",
    "safety_ugv_violations",
    "safety_ugv_violation_s",
    "safety_ugv_contacts",
    "safety_ugv_contact_s",
)
SAFETY_UAV_KEYS = (
    "safety_uav_horizontal_sep_m",
    "safety_uav_vertical_sep_m",
    "safety_uav_min_horizontal_m",
    "safety_uav_min_vertical_m",
    "safety_uav_min_distance_m",
    "safety_uav_losses",
    "safety_uav_loss_s",
)
SAFETY_SUMMARY_KEYS = ("safety_samples", "safety_span_s", *SAFETY_UGV_KEYS, *SAFETY_UAV_KEYS)


@dataclass(frozen=True)
class SeparationAlert:
    """A pair inside a threshold now: kind "ugv_radius", "ugv_contact" or "uav_loss"."""

    kind: str
    ids: tuple[int, int]
    distance_m: float
    since_s: float


def _all_pairs(n: int) -> tuple[IntArray, IntArray]:
    i, j = np.triu_indices(n, k=1)
    return i.astype(np.int64), j.astype(np.int64)


def _crossing(r_prev: Array, r_now: Array, radius: float, entering: bool) -> Array:
    """Fraction s in [0, 1] of the way from the previous sample where the straight line
    r_prev + (r_now - r_prev) s crosses |r| = radius (entering: the first, else the last)."""
    d = r_now - r_prev
    a = np.sum(d * d, axis=-1)
    b = 2.0 * np.sum(r_prev * d, axis=-1)
    c = np.sum(r_prev * r_prev, axis=-1) - radius * radius
    root = np.sqrt(np.maximum(b * b - 4.0 * a * c, 0.0))
    safe_a = np.where(a > 0.0, a, 1.0)
    s = (-b - root) / (2.0 * safe_a) if entering else (-b + root) / (2.0 * safe_a)
    return np.where(a > 0.0, np.clip(s, 0.0, 1.0), 0.0 if entering else 1.0)


class _Episodes:
    """Episodes of pairs inside a threshold: count, total duration, the ones open now."""

    def __init__(self) -> None:
        self.open: dict[tuple[int, int], float] = {}
        self.count = 0
        self.closed_s = 0.0

    def update(
        self, keys: list[tuple[int, int]], entry_s: Array, exits: dict[tuple[int, int], float]
    ) -> None:
        for key, t_exit in exits.items():
            self.closed_s += max(0.0, t_exit - self.open.pop(key))
        for key, t_in in zip(keys, entry_s.tolist(), strict=True):
            if key not in self.open:
                self.open[key] = float(t_in)
                self.count += 1

    def total_s(self, now_s: float) -> float:
        return self.closed_s + sum(max(0.0, now_s - t) for t in self.open.values())


class SeparationMonitor:
    """Whole-run separation record of one fleet (see the module docstring)."""

    def __init__(
        self,
        ugv_radius_m: float,
        ugv_contact_m: float,
        uav_horizontal_sep_m: float,
        uav_vertical_sep_m: float,
    ) -> None:
        if not 0.0 < ugv_contact_m < ugv_radius_m:
            raise ValueError(
                f"SeparationMonitor needs 0 < ugv_contact_m < ugv_radius_m, got "
                f"{ugv_contact_m}, {ugv_radius_m}"
            )
        if not (uav_horizontal_sep_m > 0.0 and uav_vertical_sep_m > 0.0):
            raise ValueError(
                f"SeparationMonitor needs positive UAV separations, got "
                f"{uav_horizontal_sep_m}, {uav_vertical_sep_m}"
            )
        self.ugv_radius_m = float(ugv_radius_m)
        self.ugv_contact_m = float(ugv_contact_m)
        self.h_sep_m = float(uav_horizontal_sep_m)
        self.v_sep_m = float(uav_vertical_sep_m)
        self.samples = 0
        self.t_first_s: float | None = None
        self.t_last_s: float | None = None
        self.ugv_min = (np.inf, float("nan"), (-1, -1))  # distance, time, ids
        self.uav_min_h = np.inf
        self.uav_min_v = np.inf
        self.uav_min_3d = np.inf
        self._ugv_radius = _Episodes()
        self._ugv_contact = _Episodes()
        self._uav_loss = _Episodes()
        self._prev: dict[str, tuple[float, IntArray, Array]] = {}

    @classmethod
    def from_config(cls, cfg: SafetyConfig, d_m: float | None) -> SeparationMonitor:
        """A monitor with a scenario's thresholds (d_m: the flocking lattice spacing)."""
        return cls(
            cfg.ugv_radius_for(d_m),
            cfg.ugv_contact_m,
            cfg.uav_horizontal_sep_m,
            cfg.uav_vertical_sep_m,
        )

    def update(
        self,
        t_s: float,
        ugv_pos_ne_m: Array | None = None,
        uav_pos_ned_m: Array | None = None,
        ugv_ids: IntArray | None = None,
        uav_ids: IntArray | None = None,
    ) -> None:
        """One sample of the fleet (ids default to row numbers; times must not decrease)."""
        t = float(t_s)
        if self.t_last_s is not None and t < self.t_last_s:
            raise ValueError(f"SeparationMonitor.update: t_s {t} is before {self.t_last_s}")
        if ugv_pos_ne_m is not None:
            pos = np.asarray(ugv_pos_ne_m, dtype=float).reshape(-1, 2)
            self._update_ugv(t, pos, _ids(ugv_ids, len(pos)))
        if uav_pos_ned_m is not None:
            pos3 = np.asarray(uav_pos_ned_m, dtype=float).reshape(-1, 3)
            self._update_uav(t, pos3, _ids(uav_ids, len(pos3)))
        self.samples += 1
        self.t_first_s = t if self.t_first_s is None else self.t_first_s
        self.t_last_s = t

    def _update_ugv(self, t: float, pos: Array, ids: IntArray) -> None:
        n = len(pos)
        radius = self.ugv_radius_m
        if n >= 2:
            if n <= DENSE_MAX:
                i, j = _all_pairs(n)
                dist = np.linalg.norm(pos[i] - pos[j], axis=-1)
                k = int(np.argmin(dist))
                self._ugv_record(float(dist[k]), t, ids[i[k]], ids[j[k]])
                keep = dist < radius
                i, j, dist = i[keep], j[keep], dist[keep]
            else:
                tree = cKDTree(pos)
                found = tree.query_pairs(radius, output_type="ndarray").astype(np.int64)
                i, j = found[:, 0], found[:, 1]
                dist = np.linalg.norm(pos[i] - pos[j], axis=-1)
                if len(dist):
                    k = int(np.argmin(dist))
                    self._ugv_record(float(dist[k]), t, ids[i[k]], ids[j[k]])
                elif self.ugv_min[0] > radius:
                    nn_d, nn_k = tree.query(pos, k=2)
                    a = int(np.argmin(nn_d[:, 1]))
                    self._ugv_record(float(nn_d[a, 1]), t, ids[a], ids[int(nn_k[a, 1])])
        else:
            i = j = np.zeros(0, dtype=np.int64)
            dist = np.zeros(0)
        for threshold, episodes in (
            (radius, self._ugv_radius),
            (self.ugv_contact_m, self._ugv_contact),
        ):
            sel = dist < threshold
            self._episodes("ugv", t, pos, ids, i[sel], j[sel], episodes, [(slice(0, 2), threshold)])
        self._prev["ugv"] = (t, ids.copy(), pos.copy())

    def _ugv_record(self, dist: float, t: float, a: np.int64, b: np.int64) -> None:
        if dist < self.ugv_min[0]:
            lo, hi = sorted((int(a), int(b)))
            self.ugv_min = (dist, t, (lo, hi))

    def _update_uav(self, t: float, pos: Array, ids: IntArray) -> None:
        m = len(pos)
        if m >= 2:
            if m <= UAV_DENSE_MAX:
                i, j = _all_pairs(m)
            else:  # a loss is inside the ball of radius sqrt(2) H_sep with z scaled by H/V
                scaled = pos * np.array([1.0, 1.0, self.h_sep_m / self.v_sep_m])
                found = (
                    cKDTree(scaled)
                    .query_pairs(np.sqrt(2.0) * self.h_sep_m, output_type="ndarray")
                    .astype(np.int64)
                )
                i, j = found[:, 0], found[:, 1]
            d = pos[i] - pos[j]
            horiz = np.hypot(d[:, 0], d[:, 1])
            vert = np.abs(d[:, 2])
            low = vert < self.v_sep_m
            near = horiz < self.h_sep_m
            if low.any():
                self.uav_min_h = min(self.uav_min_h, float(horiz[low].min()))
            if near.any():
                self.uav_min_v = min(self.uav_min_v, float(vert[near].min()))
            if len(d):
                self.uav_min_3d = min(self.uav_min_3d, float(np.sqrt(np.min(horiz**2 + vert**2))))
            loss = low & near
            i, j = i[loss], j[loss]
        else:
            i = j = np.zeros(0, dtype=np.int64)
        limits = [(slice(0, 2), self.h_sep_m), (slice(2, 3), self.v_sep_m)]
        self._episodes("uav", t, pos, ids, i, j, self._uav_loss, limits)
        self._prev["uav"] = (t, ids.copy(), pos.copy())

    def _episodes(
        self,
        kind: str,
        t: float,
        pos: Array,
        ids: IntArray,
        i: IntArray,
        j: IntArray,
        episodes: _Episodes,
        limits: list[tuple[slice, float]],
    ) -> None:
        """Open episodes for pairs (i, j) inside now, close those no longer inside; the
        instants are interpolated on the line between the previous sample and this one."""
        a, b = np.minimum(ids[i], ids[j]), np.maximum(ids[i], ids[j])
        keys = list(zip(a.tolist(), b.tolist(), strict=True))
        inside = set(keys)
        entry = np.full(len(keys), t)
        fresh = [k for k, key in enumerate(keys) if key not in episodes.open]
        gone = [key for key in episodes.open if key not in inside]
        if not fresh and not gone:
            return
        t_prev, prev = self._positions(kind, t)
        row = {int(u): r for r, u in enumerate(ids)}
        known = [k for k in fresh if keys[k][0] in prev and keys[k][1] in prev]
        if known:
            r_prev = np.array([prev[keys[k][0]] - prev[keys[k][1]] for k in known])
            r_now = np.array([pos[row[keys[k][0]]] - pos[row[keys[k][1]]] for k in known])
            s = np.max([_crossing(r_prev[:, c], r_now[:, c], lim, True) for c, lim in limits], 0)
            entry[known] = t_prev + s * (t - t_prev)
        exits: dict[tuple[int, int], float] = {}
        if gone:
            both = [
                key
                for key in gone
                if key[0] in row and key[1] in row and key[0] in prev and key[1] in prev
            ]
            for key in gone:
                exits[key] = t_prev
            if both:
                r_prev = np.array([prev[x] - prev[y] for x, y in both])
                r_now = np.array([pos[row[x]] - pos[row[y]] for x, y in both])
                s = np.min(
                    [_crossing(r_prev[:, c], r_now[:, c], lim, False) for c, lim in limits], 0
                )
                for key, frac in zip(both, s.tolist(), strict=True):
                    exits[key] = t_prev + frac * (t - t_prev)
        episodes.update(keys, entry, exits)

    def _positions(self, kind: str, t: float) -> tuple[float, dict[int, Array]]:
        """The previous sample's time and positions by id (none before the first)."""
        if kind not in self._prev:
            return t, {}
        t_prev, ids, pos = self._prev[kind]
        return t_prev, {int(u): pos[r] for r, u in enumerate(ids)}

    def alerts(self) -> list[SeparationAlert]:
        """The pairs inside a threshold at the last sample, with when they went inside."""
        out: list[SeparationAlert] = []
        for kind, episodes, name in (
            ("ugv", self._ugv_radius, "ugv_radius"),
            ("ugv", self._ugv_contact, "ugv_contact"),
            ("uav", self._uav_loss, "uav_loss"),
        ):
            prev = self._positions(kind, 0.0)[1]
            for (a, b), since in sorted(episodes.open.items()):
                dist = float(np.linalg.norm(prev[a] - prev[b]))
                out.append(SeparationAlert(name, (a, b), dist, since))
        return out

    def summary(self, ugv: bool = True, uav: bool = True) -> dict[str, Any]:
        """Flat `safety_*` keys for the whole run (None where nothing was seen); a mission
        without UGVs (or UAVs) leaves their keys out."""
        now = self.t_last_s if self.t_last_s is not None else 0.0
        span = now - self.t_first_s if self.t_first_s is not None else 0.0
        dist, t_min, pair = self.ugv_min

        def finite(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        out = {
            "safety_samples": self.samples,
            "safety_span_s": span,
            "safety_ugv_radius_m": self.ugv_radius_m,
            "safety_ugv_contact_m": self.ugv_contact_m,
            "safety_ugv_min_distance_m": finite(dist),
            "safety_ugv_min_t_s": finite(t_min) if np.isfinite(dist) else None,
            "safety_ugv_min_ids": list(pair) if np.isfinite(dist) else None,
            "safety_ugv_violations": self._ugv_radius.count,
            "safety_ugv_violation_s": self._ugv_radius.total_s(now),
            "safety_ugv_contacts": self._ugv_contact.count,
            "safety_ugv_contact_s": self._ugv_contact.total_s(now),
            "safety_uav_horizontal_sep_m": self.h_sep_m,
            "safety_uav_vertical_sep_m": self.v_sep_m,
            "safety_uav_min_horizontal_m": finite(self.uav_min_h),
            "safety_uav_min_vertical_m": finite(self.uav_min_v),
            "safety_uav_min_distance_m": finite(self.uav_min_3d),
            "safety_uav_losses": self._uav_loss.count,
            "safety_uav_loss_s": self._uav_loss.total_s(now),
        }
        drop = (() if ugv else SAFETY_UGV_KEYS) + (() if uav else SAFETY_UAV_KEYS)
        return {k: v for k, v in out.items() if k not in drop}


def _ids(ids: IntArray | None, n: int) -> IntArray:
    if ids is None:
        return np.arange(n, dtype=np.int64)
    out = np.asarray(ids, dtype=np.int64).reshape(-1)
    if len(out) != n:
        raise ValueError(f"SeparationMonitor.update: {len(out)} ids for {n} positions")
    return out

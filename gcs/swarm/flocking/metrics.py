"""Flocking mission metrics, per time step and summarized.

"Converged" at a sample: mean neighbour distance error <= 0.1 d, mean velocity mismatch to the
leader <= 1 m/s, one connected component, centroid-to-leader distance <= 10 m and no UGV pair
closer than 0.5 d. The convergence time is the first sample from which that holds for 10 s.
Summary values are means over the last 30 s, except the minimum distances (the minimum over
that window: a mean of minima would hide a close pass) and the component count (its maximum).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

Array = NDArray[np.float64]

CONVERGED_HOLD_S = 10.0
STEADY_WINDOW_S = 30.0
_DENSE_MAX = 400


def _pairs_within(pos: Array, radius: float) -> tuple[NDArray[np.int64], Array]:
    """Pairs (E, 2) closer than radius and their distances."""
    n = len(pos)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0)
    if n <= _DENSE_MAX:
        i, j = np.triu_indices(n, k=1)
        d = np.linalg.norm(pos[i] - pos[j], axis=-1)
        keep = d <= radius
        return np.stack([i[keep], j[keep]], axis=-1), d[keep]
    pairs = cKDTree(pos).query_pairs(radius, output_type="ndarray").astype(np.int64)
    return pairs, np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=-1)


def _components(pairs: NDArray[np.int64], n: int) -> int:
    """Connected components of the neighbour graph (union-find over the pair list)."""
    parent = list(range(n))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    count = n
    for i, j in pairs.tolist():
        ri, rj = root(i), root(j)
        if ri != rj:
            parent[ri] = rj
            count -= 1
    return count


def min_pair_distance(pos: Array) -> float:
    """Smallest distance between any two points (inf for fewer than two)."""
    n = len(pos)
    if n < 2:
        return float("inf")
    if n <= _DENSE_MAX:
        i, j = np.triu_indices(n, k=1)
        return float(np.min(np.linalg.norm(pos[i] - pos[j], axis=-1)))
    d, _ = cKDTree(pos).query(pos, k=2)
    return float(np.min(d[:, 1]))


def ugv_metrics(
    pos_ne_m: Array,
    vel_ne_m_s: Array,
    leader_pos_ne_m: Array,
    leader_vel_ne_m_s: Array,
    d_m: float,
    range_m: float,
) -> dict[str, float]:
    """One sample of the UGV flock: neighbour error, mismatch, following, spacing, components."""
    n = len(pos_ne_m)
    pairs, dist = _pairs_within(pos_ne_m, range_m)
    err = np.abs(dist - d_m)
    components = _components(pairs, n)
    mismatch = np.linalg.norm(vel_ne_m_s - leader_vel_ne_m_s, axis=-1)
    return {
        "neighbor_error_mean_m": float(err.mean()) if len(err) else float("nan"),
        "neighbor_error_max_m": float(err.max()) if len(err) else float("nan"),
        "velocity_mismatch_m_s": float(mismatch.mean()) if n else float("nan"),
        "leader_following_error_m": float(np.linalg.norm(pos_ne_m.mean(axis=0) - leader_pos_ne_m))
        if n
        else float("nan"),
        "min_ugv_pair_distance_m": min_pair_distance(pos_ne_m),
        "ugv_components": float(components),
    }


def is_converged(sample: dict[str, float], d_m: float) -> bool:
    """The issue's convergence test for one sample."""
    return bool(
        sample["neighbor_error_mean_m"] <= 0.1 * d_m
        and sample["velocity_mismatch_m_s"] <= 1.0
        and sample["ugv_components"] == 1
        and sample["leader_following_error_m"] <= 10.0
        and sample["min_ugv_pair_distance_m"] >= 0.5 * d_m
    )


def convergence_time(
    t_s: Array, converged: Sequence[bool], hold_s: float = CONVERGED_HOLD_S
) -> float | None:
    """First time from which `converged` holds for hold_s (None if never)."""
    t = np.asarray(t_s, dtype=float)
    ok = np.asarray(converged, dtype=bool)
    start = None
    for k in range(len(t)):
        if not ok[k]:
            start = None
            continue
        if start is None:
            start = k
        if t[k] - t[start] >= hold_s - 1e-9:
            return float(t[start])
    return None


def uav_metrics(uav_pos_ned_m: Array, centre_ne_m: Array) -> dict[str, Any]:
    """Horizontal distance of each UAV to the true UGV centre, and the closest UAV pair (3-D)."""
    horiz = np.linalg.norm(uav_pos_ned_m[:, :2] - centre_ne_m, axis=-1)
    return {
        "uav_center_distance_each_m": horiz,
        "uav_center_distance_m": float(horiz.mean()) if len(horiz) else float("nan"),
        "min_uav_pair_distance_m": min_pair_distance(uav_pos_ned_m),
    }


@dataclass
class FlockingRecorder:
    """Accumulates samples and control-step times; builds the series and the summary."""

    d_m: float
    range_m: float
    samples: list[dict[str, Any]] = field(default_factory=list)
    control_t_s: list[float] = field(default_factory=list)
    control_ms: list[float] = field(default_factory=list)
    control_cpu_ms: list[float] = field(default_factory=list)

    def record(
        self,
        t_s: float,
        ugv_pos: Array,
        ugv_vel: Array,
        leader_pos: Array,
        leader_vel: Array,
        uav_pos_ned: Array | None = None,
        uav_speed: Array | None = None,
    ) -> dict[str, Any]:
        """Add one sample (UAV values only when UAVs exist)."""
        sample: dict[str, Any] = {"t_s": float(t_s)}
        sample.update(ugv_metrics(ugv_pos, ugv_vel, leader_pos, leader_vel, self.d_m, self.range_m))
        sample["converged"] = is_converged(sample, self.d_m)
        if uav_pos_ned is not None and len(uav_pos_ned):
            sample.update(uav_metrics(uav_pos_ned, ugv_pos.mean(axis=0)))
            if uav_speed is not None:
                sample["uav_speed_min_m_s"] = float(np.min(uav_speed))
        self.samples.append(sample)
        return sample

    def record_control_step(
        self, t_s: float, compute_s: float, compute_cpu_s: float = float("nan")
    ) -> None:
        """One planning step's wall-clock (and, where known, CPU) compute time."""
        self.control_t_s.append(float(t_s))
        self.control_ms.append(1000.0 * compute_s)
        self.control_cpu_ms.append(1000.0 * compute_cpu_s)

    def series(self) -> dict[str, Any]:
        """Column-wise time series (lists), plus the control-step times on their own clock."""
        out: dict[str, Any] = {}
        keys = list(self.samples[0]) if self.samples else []
        for k in keys:
            out[k] = [s.get(k) for s in self.samples]
        out["control_t_s"] = list(self.control_t_s)
        out["control_step_ms"] = list(self.control_ms)
        if np.isfinite(self.control_cpu_ms).any():  # only where the caller measured it
            out["control_step_cpu_ms"] = list(self.control_cpu_ms)
        return out

    def summary(self) -> dict[str, Any]:
        """The results.json flocking keys."""
        if not self.samples:
            raise ValueError("no samples recorded")
        t = np.array([s["t_s"] for s in self.samples])
        win = t >= t[-1] - STEADY_WINDOW_S

        def col(key: str, whole_run: bool = False) -> Array:
            v = np.array([s.get(key, np.nan) for s in self.samples], dtype=float)
            return v if whole_run else v[win]

        def mean(key: str) -> float | None:
            v = col(key)
            v = v[np.isfinite(v)]
            return float(v.mean()) if len(v) else None

        def minimum(key: str, whole_run: bool = False) -> float | None:
            v = col(key, whole_run)
            v = v[np.isfinite(v)]
            return float(v.min()) if len(v) else None

        comps = col("ugv_components")
        return {
            "convergence_time_s": convergence_time(t, [s["converged"] for s in self.samples]),
            "mean_neighbor_distance_error_m": mean("neighbor_error_mean_m"),
            "velocity_mismatch_m_s": mean("velocity_mismatch_m_s"),
            "leader_following_error_m": mean("leader_following_error_m"),
            "min_ugv_pair_distance_m": minimum("min_ugv_pair_distance_m"),
            # the whole mission, transient included (the spawn and lossy links bring pairs
            # far closer in the first seconds than in the steady state)
            "min_ugv_pair_distance_all_m": minimum("min_ugv_pair_distance_m", whole_run=True),
            "ugv_components": int(np.max(comps)) if len(comps) else None,
            "uav_center_distance_m": mean("uav_center_distance_m"),
            "min_uav_pair_distance_m": minimum("min_uav_pair_distance_m"),
            "control_step_ms_median": float(np.median(self.control_ms))
            if self.control_ms
            else None,
        }

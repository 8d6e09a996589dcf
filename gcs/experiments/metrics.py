"""From one run's summary to a flat row of scalars, and what each key means for the tables.

A run is a black box that returns the results.json summary (nested: coverage_fraction is
an object of seconds -> fraction). Sweeps need flat columns, so nested keys are joined with dots
(coverage_fraction.1800). Two derived keys make the chapter's comparisons readable without
post-processing: targets_found_at.T (targets first detected by each coverage checkpoint T) and
t_95_coverage_s (from the search engine's extra, when present).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from gcs.engines.results import FLOCKING_SUMMARY_KEYS, SEARCH_SUMMARY_KEYS

Scalar = float | int | str | None

# Time-to-event keys: null means "never reached"; tables show the fraction reached and the
# statistics of the runs that reached it.
EVENT_KEYS = ("convergence_time_s", "target_first_detection_s", "t_95_coverage_s")
DERIVED_KEYS = ("targets_found_at", "t_95_coverage_s")
EXTRA_KEYS = ("t_95_coverage_s",)

HEADLINE_METRICS: dict[str, tuple[str, ...]] = {
    "flocking": (
        "convergence_time_s",
        "velocity_mismatch_m_s",
        "leader_following_error_m",
        "mean_neighbor_distance_error_m",
        "min_ugv_pair_distance_m",
        "control_step_ms_median",
    ),
    "search": (
        "targets_found_at.1800",
        "targets_found_at.3600",
        "targets_found",
        "coverage_fraction.1800",
        "coverage_fraction.3600",
        "t_95_coverage_s",
        "false_detections",
        "threat_violations",
        "decision_ms_median",
    ),
}
# Time series kept per run (decimated to CURVE_POINTS) for the interval bands across runs.
CURVE_KEYS: dict[str, tuple[str, ...]] = {
    "flocking": (
        "leader_following_error_m",
        "neighbor_error_mean_m",
        "velocity_mismatch_m_s",
        "min_ugv_pair_distance_m",
        "uav_center_distance_m",
    ),
    "search": ("coverage_fraction", "targets_found", "false_detections", "entropy_bits"),
}
CURVE_POINTS = 241

MISSION_KEYS: dict[str, tuple[str, ...]] = {
    "flocking": FLOCKING_SUMMARY_KEYS,
    "search": SEARCH_SUMMARY_KEYS + DERIVED_KEYS,
}


def flatten(value: Any, prefix: str = "") -> dict[str, Scalar]:
    """Nested mappings/sequences -> {dotted.key: scalar}; numpy -> Python; NaN/inf -> None;
    bool -> 0/1 (so a flag's mean is a fraction)."""
    out: dict[str, Scalar] = {}
    if isinstance(value, Mapping):
        for k, v in value.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(value, (list, tuple, np.ndarray)):
        for i, v in enumerate(value):
            out.update(flatten(v, f"{prefix}.{i}" if prefix else str(i)))
        return out
    if not prefix:
        raise ValueError(f"cannot flatten a bare scalar {value!r} without a key")
    out[prefix] = scalar(value)
    return out


def scalar(value: Any) -> Scalar:
    """One cell value: int, finite float, str or None."""
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return str(value)


def targets_found_at(
    first_detection_s: Mapping[str, Any],
    checkpoints_s: Iterable[float],
    duration_s: float = math.inf,
) -> dict[str, int | None]:
    """Targets first detected at or before each checkpoint (found at 30/60/120 min);
    None past the mission's end, like coverage_fraction."""
    times = [float(t) for t in first_detection_s.values() if t is not None]
    return {
        f"{c:g}": sum(1 for t in times if t <= c + 1e-9) if c <= duration_s + 1e-9 else None
        for c in checkpoints_s
    }


def run_metrics(
    summary: Mapping[str, Any],
    extra: Mapping[str, Any] | None = None,
    duration_s: float = math.inf,
) -> dict[str, Scalar]:
    """The flat metric row of one run: its summary plus the derived keys that apply.

    targets_found_at uses the coverage checkpoints (the summary's coverage_fraction keys).
    """
    row = flatten(summary)
    first = summary.get("target_first_detection_s")
    coverage = summary.get("coverage_fraction")
    if isinstance(first, Mapping) and isinstance(coverage, Mapping):
        checkpoints = sorted(float(k) for k in coverage)
        found = targets_found_at(first, checkpoints, duration_s)
        row.update(flatten({"targets_found_at": found}))
    for key in EXTRA_KEYS:
        if extra and key in extra and not isinstance(extra[key], (Mapping, list, tuple)):
            row[key] = scalar(extra[key])
    link = extra.get("mavlink") if extra else None
    if isinstance(link, Mapping) and isinstance(link.get("events"), list):
        # a vehicle declared lost (heartbeat timeout) in a MAVLink run: on a machine too busy
        # for the time scale this is where it shows, so every table carries the count
        row["link_lost_events"] = sum(1 for e in link["events"] if e.get("kind") == "lost")
    return row


def run_curves(series: Mapping[str, Any], mission: str) -> dict[str, list[float | None]]:
    """The mission's curve keys on a common grid of at most CURVE_POINTS samples ("t_s" plus
    each key present), taken as every k-th sample so values stay the run's own."""
    t = series.get("t_s")
    if not isinstance(t, list) or not t:
        return {}
    step = max(1, math.ceil(len(t) / CURVE_POINTS))
    idx = list(range(0, len(t), step))
    if idx[-1] != len(t) - 1:
        idx.append(len(t) - 1)
    out: dict[str, list[float | None]] = {"t_s": [float(t[i]) for i in idx]}
    for key in CURVE_KEYS.get(mission, ()):
        col = series.get(key)
        if isinstance(col, list) and len(col) == len(t):
            out[key] = [scalar(col[i]) for i in idx]  # type: ignore[misc]
    return out


def root(key: str) -> str:
    """The summary key a flat column comes from: coverage_fraction.1800 -> coverage_fraction."""
    return key.split(".", 1)[0]


def is_event_key(key: str) -> bool:
    """Whether null in this column means "not reached" (a time to an event)."""
    return root(key) in EVENT_KEYS


def is_timing_key(key: str) -> bool:
    """Whether a column measures compute time (wall clock): it varies run to run, machine to
    machine, so it is excluded when runs are compared for reproducibility."""
    return root(key).endswith(("_ms_median", "_ms"))


def matches(metric: str, key: str) -> bool:
    """Whether flat column `key` is (or lies under) the requested metric name."""
    return key == metric or key.startswith(metric + ".")


def check_metrics(metrics: Iterable[str], mission: str) -> None:
    """Refuse metric names the mission's summary cannot contain (typos fail before the sweep)."""
    known = MISSION_KEYS.get(mission, ())
    for m in metrics:
        if root(m) not in known:
            raise ValueError(
                f"metric {m!r} is not a {mission} summary key (known: {', '.join(known)})"
            )

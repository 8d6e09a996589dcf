"""`DIR/results.json`: the one results format both engines write."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from gcs.domain.jsonable import jsonable

FLOCKING_SUMMARY_KEYS = (
    "convergence_time_s",
    "mean_neighbor_distance_error_m",
    "velocity_mismatch_m_s",
    "leader_following_error_m",
    "min_ugv_pair_distance_m",
    "min_ugv_pair_distance_all_m",
    "ugv_components",
    "uav_center_distance_m",
    "min_uav_pair_distance_m",
    "control_step_ms_median",
)
SEARCH_SUMMARY_KEYS = (
    "coverage_fraction",
    "target_first_detection_s",
    "targets_found",
    "false_detections",
    "threat_violations",
    "path_length_m",
    "decision_ms_median",
)


def write_results(
    out_dir: str | Path,
    scenario: str,
    seed: int,
    engine: str,
    summary: Mapping[str, Any],
    series: Mapping[str, Any],
    extra: Mapping[str, Any] | None = None,
) -> Path:
    """Write results.json (atomically: temp file then rename) and return its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    doc: dict[str, Any] = {
        "scenario": scenario,
        "seed": int(seed),
        "engine": engine,
        "summary": jsonable(summary),
        "series": jsonable(series),
    }
    if extra:
        doc.update(jsonable(extra))
    path = out / "results.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1, allow_nan=False), encoding="utf-8")
    tmp.replace(path)
    return path


def read_results(path: str | Path) -> dict[str, Any]:
    """Load a results.json (a directory is taken to contain one)."""
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    return json.loads(p.read_text(encoding="utf-8"))

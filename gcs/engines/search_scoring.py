"""Score a MAVLink search mission against the simulator's truth log, after the mission.

The control center declared detections from observations alone; which declaration found
which target (and which were false) needs the targets' true positions at the time of the
observation, which only the simulator knows. Same rules as the direct engine
(gcs.swarm.search.metrics): a declaration within match_radius of a target's true position
finds it; one that matches nothing when first declared is a false detection.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gcs.config.scenario import Scenario
from gcs.services.programs.search import Declared
from gcs.swarm.search.map import Detection
from gcs.swarm.search.metrics import SearchMetrics
from vehicles_sim.truth_log import read_truth

MATCH_CELLS = 1.5  # match radius in cells, as the direct engine


def score_search(
    scenario: Scenario, summary: dict[str, Any], declared: list[Declared], truth_path: Path
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Summary with the truth-dependent keys filled, and scoring details for `extra`."""
    assert scenario.world is not None
    header, rows = read_truth(truth_path)
    ids = header.get("target_ids") or [t.id for t in scenario.world.targets]
    area = scenario.world.area
    metrics = SearchMetrics(ids, np.ones(area.n_cells, dtype=bool), MATCH_CELLS * area.cell_size_m)
    times = np.array([r["t_s"] for r in rows], dtype=float)
    for d in sorted(declared, key=lambda x: x.t_s):
        k = int(np.searchsorted(times, d.vehicle_t_s, side="right")) - 1
        truth = (
            np.asarray(rows[max(k, 0)].get("targets_ne_m", []), dtype=float)
            if rows
            else np.zeros((0, 2))
        )
        det = d.detection
        detection = Detection(
            id=int(det["id"]),
            cell=int(det["cell"]),
            pos_ne_m=(float(det["pos_ne_m"][0]), float(det["pos_ne_m"][1])),
            first_s=float(det["first_s"]),
            last_s=float(det["last_s"]),
            probability=float(det["probability"]),
            prior_id=det.get("prior_id"),
        )
        metrics.on_detections(d.t_s, [detection], truth)
    out = dict(summary)
    out["target_first_detection_s"] = dict(metrics.first_detection_s)
    out["targets_found"] = metrics.found()
    out["false_detections"] = len(metrics.false_ids)
    truth_violations = int(sum(rows[-1].get("violations", []))) if rows else 0
    gcs_violations = summary.get("threat_violations")
    out["threat_violations"] = max(truth_violations, int(gcs_violations or 0))
    extra = {
        "truth_rows": len(rows),
        "declarations": len(declared),
        "threat_violations_truth": truth_violations,
        "threat_violations_telemetry": gcs_violations,
    }
    return out, extra

"""Search mission metrics (the search keys of results.json), scored against ground truth.

Engines feed it what happened (cells observed, detections declared, violations, the truth at
each declaration); the control center's decisions never see it. Definitions:
- coverage: fraction of the searchable cells (centre outside every zone forbidden at search
  altitude) observed at least once.
- a declared detection finds a target when it lies within match_radius_m of the target's true
  position at the time of the declaration; a detection that matches no target when it is first
  declared is a false detection.
- entropy: the control center's map entropy (bits), sampled.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.swarm.search.map import Detection

Array = NDArray[np.float64]

DEFAULT_CHECKPOINTS_S = (600.0, 1200.0, 1800.0, 2400.0, 3000.0, 3600.0, 4800.0, 6000.0, 7200.0)


class SearchMetrics:
    """Accumulates a run's coverage, detections, violations and time series."""

    def __init__(
        self,
        target_ids: Sequence[str],
        searchable: NDArray[np.bool_],
        match_radius_m: float,
        checkpoints_s: Sequence[float] = DEFAULT_CHECKPOINTS_S,
    ) -> None:
        self.target_ids = list(target_ids)
        self.searchable = np.asarray(searchable, dtype=bool)
        self.n_searchable = max(1, int(np.count_nonzero(self.searchable)))
        self.match_radius_m = float(match_radius_m)
        self.checkpoints_s = tuple(float(c) for c in checkpoints_s)
        self.observed = np.zeros(len(self.searchable), dtype=bool)
        self.first_detection_s: dict[str, float | None] = dict.fromkeys(self.target_ids)
        self.false_ids: set[int] = set()
        self._seen_ids: set[int] = set()
        self.violations = 0
        self.series: dict[str, list[float]] = {
            "t_s": [],
            "coverage_fraction": [],
            "entropy_bits": [],
            "targets_found": [],
            "false_detections": [],
        }

    def observe_cells(self, cells: ArrayLike) -> None:
        """Cells one look covered."""
        self.observed[np.asarray(cells, dtype=np.int64)] = True

    def coverage(self) -> float:
        """Current coverage fraction."""
        return float(np.count_nonzero(self.observed & self.searchable)) / self.n_searchable

    def found(self) -> int:
        """Distinct true targets found so far."""
        return sum(v is not None for v in self.first_detection_s.values())

    def on_detections(self, t_s: float, detections: Sequence[Detection], truth_ne_m: Array) -> None:
        """Score declarations (new or updated) against the truth at t_s."""
        truth = np.asarray(truth_ne_m, dtype=float).reshape(-1, 2)
        for det in detections:
            d = (
                np.hypot(truth[:, 0] - det.pos_ne_m[0], truth[:, 1] - det.pos_ne_m[1])
                if len(truth)
                else np.zeros(0)
            )
            hit = np.flatnonzero(d <= self.match_radius_m)
            first = det.id not in self._seen_ids
            self._seen_ids.add(det.id)
            if len(hit) == 0:
                if first:
                    self.false_ids.add(det.id)
                continue
            for k in hit[np.argsort(d[hit])]:
                tid = self.target_ids[int(k)]
                if self.first_detection_s[tid] is None:
                    self.first_detection_s[tid] = float(t_s)
                    break

    def on_violation(self) -> None:
        """A UAV entered a forbidden zone."""
        self.violations += 1

    def sample(self, t_s: float, entropy_bits: float) -> None:
        """Append one point to every time series."""
        s = self.series
        s["t_s"].append(float(t_s))
        s["coverage_fraction"].append(self.coverage())
        s["entropy_bits"].append(float(entropy_bits))
        s["targets_found"].append(float(self.found()))
        s["false_detections"].append(float(len(self.false_ids)))

    def value_at(self, key: str, t_s: float) -> float | None:
        """A series' value at the last sample at or before t_s (None before the first)."""
        ts = np.asarray(self.series["t_s"])
        k = int(np.searchsorted(ts, t_s + 1e-9, side="right")) - 1
        if k < 0 or ts[-1] < t_s - 1e-9:
            return None
        return float(self.series[key][k])

    def time_to_coverage(self, fraction: float) -> float | None:
        """First sampled time at which coverage reached fraction (None if never)."""
        cov = np.asarray(self.series["coverage_fraction"])
        hit = np.flatnonzero(cov >= fraction)
        return float(self.series["t_s"][hit[0]]) if len(hit) else None

    def summary(self, path_length_m: float, decision_ms: Sequence[float]) -> dict[str, Any]:
        """The search summary of results.json."""
        return {
            "coverage_fraction": {
                f"{c:g}": self.value_at("coverage_fraction", c) for c in self.checkpoints_s
            },
            "target_first_detection_s": dict(self.first_detection_s),
            "targets_found": self.found(),
            "false_detections": len(self.false_ids),
            "threat_violations": self.violations,
            "path_length_m": float(path_length_m),
            "decision_ms_median": float(np.median(decision_ms)) if len(decision_ms) else None,
        }

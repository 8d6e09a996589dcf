"""The search controller as it runs in the planner process: observations in, reports out.

Observations are cast (fire and forget, in order); each decision returns the plans together
with everything the control center shows or records between decisions (map layers, the
detections declared since the last report, coverage, entropy), so the event loop never has
to reach into the worker's state.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gcs.config.search import SearchConfig
from gcs.config.vehicles import UavFleetConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.search.controller import SearchController, UavSearchState
from gcs.swarm.search.map import Detection
from gcs.swarm.search.track_plan import TrackPlan


@dataclass(frozen=True)
class SearchReport:
    """One decision's output and the map's state at that moment (mission time t_s)."""

    t_s: float
    plans: dict[int, TrackPlan]
    found: list[tuple[float, Detection]]
    detections: list[Detection]
    coverage_fraction: float
    entropy_bits: float
    layers: dict[str, np.ndarray] = field(repr=False)
    decision_ms: list[float] = field(repr=False)
    observations: int = 0
    rejected: list[str] = field(default_factory=list)


class SearchWorker:
    """Owns a SearchController; every method is called from the planner process."""

    def __init__(
        self,
        search_cfg: SearchConfig,
        area: AreaConfig,
        threats: list[ThreatZone],
        sensor: SensorConfig,
        uav: UavFleetConfig,
        seed: int,
    ) -> None:
        self.ctrl = SearchController(search_cfg, area, threats, sensor, uav, seed)
        self._found: list[tuple[float, Detection]] = []
        self._rejected: list[str] = []
        self.observations = 0

    def ingest(
        self,
        uav_id: int,
        t_s: float,
        pos_ne_m: tuple[float, float],
        cells: np.ndarray,
        detected: np.ndarray,
    ) -> None:
        """One SWARM_SEARCH_OBS part; malformed input is remembered, never raised."""
        try:
            found = self.ctrl.ingest(uav_id, t_s, pos_ne_m, cells, detected)
        except ValueError as exc:
            self._rejected.append(str(exc))
            return
        self.observations += 1
        self._found.extend((t_s, d) for d in found)

    def report(self, t_s: float, plans: dict[int, TrackPlan] | None = None) -> SearchReport:
        """The current map state (and plans, if a decision was just made)."""
        found, self._found = self._found, []
        rejected, self._rejected = self._rejected, []
        c = self.ctrl
        return SearchReport(
            t_s=t_s,
            plans=plans or {},
            found=found,
            detections=c.detections(),
            coverage_fraction=c.coverage_fraction(),
            entropy_bits=c.entropy_bits(),
            layers={
                "probability": c.probability(),
                "certainty": c.certainty(),
                "hormone": c.hormone_map(),
                "observed": c.observed().astype(float),
            },
            decision_ms=list(c.decision_ms),
            observations=self.observations,
            rejected=rejected,
        )

    def decide(self, now_s: float, states: Mapping[int, UavSearchState]) -> SearchReport:
        """Plan every UAV's next track points and report."""
        return self.report(now_s, self.ctrl.decide(now_s, states))

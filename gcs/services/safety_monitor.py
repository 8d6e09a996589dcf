"""The operator's closest-approach monitor: how close vehicles come, from telemetry, live.

The same SeparationMonitor the engines run on simulator truth (gcs/swarm/safety.py) runs here
on what the control center knows: each connected vehicle's latest position, carried along its
velocity to a common time (telemetry of different vehicles is a few tens of milliseconds
apart; a short hold keeps a silent vehicle from being extrapolated far). A pair entering a
safety radius is a fleet event (the dashboard's alert); the whole-run record restarts with
each mission, so a mission's results carry its own telemetry-based separation.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from gcs.clock import SimClock
from gcs.config.scenario import Scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState, VehicleKind
from gcs.services.background import BackgroundLoop
from gcs.services.fleet_store import FleetEvent, FleetStore, VehicleRecord
from gcs.swarm.safety import SeparationAlert, SeparationMonitor

log = logging.getLogger(__name__)

MAX_EXTRAPOLATION_S = 1.0
ALERT_KINDS = {"ugv_radius": "UGV pair inside the safety radius",
               "ugv_contact": "UGV pair in contact",
               "uav_loss": "UAV separation lost"}  # fmt: skip


class LiveSafetyMonitor:
    """Feeds a SeparationMonitor from the fleet store at `rate_hz` (simulated time)."""

    def __init__(
        self, store: FleetStore, clock: SimClock, scenario: Scenario, rate_hz: float = 5.0
    ) -> None:
        if rate_hz <= 0.0:
            raise ValueError(f"safety monitor rate_hz must be > 0, got {rate_hz}")
        self.store = store
        self.clock = clock
        self.scenario = scenario
        self.period_s = 1.0 / rate_hz
        self.monitor = self._new_monitor()
        self._alerting: set[tuple[str, tuple[int, int]]] = set()
        self._loop = BackgroundLoop("safety-monitor", self._run)

    def _new_monitor(self) -> SeparationMonitor:
        d_m = self.scenario.flocking.d_m if self.scenario.flocking is not None else None
        return SeparationMonitor.from_config(self.scenario.safety, d_m)

    def start(self) -> None:
        """Start sampling."""
        self._loop.start()

    async def stop(self) -> None:
        """Stop sampling."""
        await self._loop.stop()

    def reset(self) -> None:
        """A new whole-run record (a mission starts)."""
        self.monitor = self._new_monitor()
        self._alerting.clear()

    async def _run(self) -> None:
        while True:
            self.sample(self.clock.now_s())
            await self.clock.sleep(self.period_s)

    def sample(self, now_s: float) -> None:
        """One sample of every connected vehicle with a position, at control-center time now_s."""
        ugv_ids, ugv_pos, uav_ids, uav_pos = [], [], [], []
        for rec in self.store.records.values():
            if rec.link_state != LinkState.CONNECTED or rec.pos_ned_m is None:
                continue
            pos = _carried(rec, now_s)
            if rec.kind == VehicleKind.UGV:
                ugv_ids.append(rec.id.numeric)
                ugv_pos.append(pos[:2])
            elif rec.kind == VehicleKind.UAV:
                uav_ids.append(rec.id.numeric)
                uav_pos.append(pos)
        if self.monitor.t_last_s is not None and now_s < self.monitor.t_last_s:
            return
        self.monitor.update(
            now_s,
            np.array(ugv_pos, dtype=float).reshape(-1, 2),
            np.array(uav_pos, dtype=float).reshape(-1, 3),
            np.array(ugv_ids, dtype=np.int64),
            np.array(uav_ids, dtype=np.int64),
        )
        self._announce(now_s)

    def _announce(self, now_s: float) -> None:
        current = {(a.kind, a.ids): a for a in self.monitor.alerts()}
        for key, alert in current.items():
            if key not in self._alerting:
                detail = describe(alert)
                log.warning("safety: %s", detail)
                self.store.emit(FleetEvent(now_s, "safety", None, detail))
        self._alerting = set(current)

    def alerts(self) -> list[dict[str, Any]]:
        """The pairs inside a threshold now, for the API and the dashboard."""
        return [
            {
                "kind": a.kind,
                "vehicles": [str(VehicleId.from_numeric(i)) for i in a.ids],
                "distance_m": round(a.distance_m, 2),
                "since_s": a.since_s,
                "text": describe(a),
            }
            for a in self.monitor.alerts()
        ]

    def summary(self) -> dict[str, Any]:
        """Whole-run record since the last reset, as `telemetry_safety_*` keys (the engines'
        `safety_*` keys are simulator truth)."""
        return {f"telemetry_{k}": v for k, v in self.monitor.summary().items()}


def _carried(rec: VehicleRecord, now_s: float) -> np.ndarray:
    pos = np.asarray(rec.pos_ned_m, dtype=float)
    if rec.vel_ned_m_s is None or rec.pos_received_s is None:
        return pos
    age = min(max(now_s - rec.pos_received_s, 0.0), MAX_EXTRAPOLATION_S)
    return pos + np.asarray(rec.vel_ned_m_s, dtype=float) * age


def describe(alert: SeparationAlert) -> str:
    """'UGV pair inside the safety radius: 0-101 and 0-102, 3.2 m'."""
    a, b = (str(VehicleId.from_numeric(i)) for i in alert.ids)
    return f"{ALERT_KINDS.get(alert.kind, alert.kind)}: {a} and {b}, {alert.distance_m:.1f} m"

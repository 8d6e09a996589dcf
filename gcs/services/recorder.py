"""Recorder: puts the control center's facts into the mission database and .tlog files.

- fleet events, commands with their ACK results, mission rows and transitions -> SQLite;
- every datagram of every link, both directions -> DIR/linkN-<start>.tlog (signing keys never);
- a per-mission sink for the programs' metrics, detections and observations.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

import numpy as np

from gcs.services.commander import CommandResult
from gcs.services.control_center import ControlCenter
from gcs.services.fleet_store import FleetEvent
from gcs.services.missions import Mission, MissionManager
from gcs.store.db import MissionDB
from gcs.store.tlog import TlogWriter

log = logging.getLogger(__name__)


class DbSink:
    """A mission's sink writing straight to the database."""

    def __init__(self, db: MissionDB, mission: Mission) -> None:
        self.db = db
        self.mission = mission

    def clock(
        self, started_wall: float, paused_total_s: float, paused_at_wall: float | None
    ) -> None:
        """Anchor the mission clock in wall time (what recovery needs)."""
        self.mission.clock = (started_wall, paused_total_s, paused_at_wall)
        save_mission(self.db, self.mission)

    def metric(self, t_s: float, sample: dict[str, Any]) -> None:
        """One metric sample."""
        self.db.add_metrics(self.mission.id, t_s, sample)

    def detection(self, t_s: float, detection: dict[str, Any]) -> None:
        """One declared detection."""
        self.db.add_detection(self.mission.id, t_s, detection)

    def observation(
        self,
        vehicle: int,
        t_s: float,
        pos_ne_m: tuple[float, float],
        cells: np.ndarray,
        detected: np.ndarray,
    ) -> None:
        """One ingested observation."""
        self.db.add_observation(self.mission.id, vehicle, t_s, pos_ne_m, cells, detected)


def save_mission(db: MissionDB, mission: Mission) -> None:
    """Write the mission row as it is now."""
    rec = mission.record
    started_wall, paused_total, paused_at = mission.clock
    db.save_mission(
        rec.id,
        rec.scenario,
        rec.kind,
        rec.state.value,
        mission.seed,
        mission.scenario.model_dump_json(),
        mission.scenario.time_scale,
        created_s=rec.created_s,
        started_s=rec.started_s,
        ended_s=rec.ended_s,
        reason=rec.reason,
        started_wall=started_wall,
        paused_total_s=paused_total,
        paused_at_wall=paused_at,
    )


class Recorder:
    """Wires the database and the tlogs to a control center and its mission manager."""

    def __init__(
        self,
        cc: ControlCenter,
        missions: MissionManager,
        db: MissionDB | None,
        tlog_dir: Path | None,
    ) -> None:
        self.cc = cc
        self.missions = missions
        self.db = db
        self.tlog_dir = tlog_dir
        self.tlogs: dict[int, TlogWriter] = {}
        self._history_len: dict[str, int] = {}

    def attach(self) -> None:
        """Start recording."""
        if self.db is not None:
            self.cc.store.on_event(self._on_event)
            self.cc.commander.on_result.append(self._on_command)
            self.missions.on_transition = self._on_transition
            self.missions.sink_factory = lambda m: DbSink(self.db, m)  # type: ignore[arg-type]
        if self.tlog_dir is not None:
            stamp = time.strftime("%Y%m%d-%H%M%S")
            for link in range(self.cc.n_links):
                self.tlogs[link] = TlogWriter(self.tlog_dir / f"link{link}-{stamp}.tlog")
            self.cc.raw_listeners.append(self._on_raw)

    def close(self) -> None:
        """Flush and close the logs (the database stays open for reading)."""
        if self._on_raw in self.cc.raw_listeners:
            self.cc.raw_listeners.remove(self._on_raw)
        for w in self.tlogs.values():
            w.close()

    def mark_recorded(self, mission: Mission) -> None:
        """A mission's transitions so far are already in the database."""
        self._history_len[mission.id] = len(mission.record.history)

    def _on_raw(self, link: int, data: bytes, outgoing: bool) -> None:
        w = self.tlogs.get(link)
        if w is not None:
            w.write(data)

    def _on_event(self, ev: FleetEvent) -> None:
        assert self.db is not None
        self.db.add_event(ev.t_s, ev.kind, str(ev.vehicle), ev.detail)

    def _on_command(self, res: CommandResult) -> None:
        assert self.db is not None
        active = self.missions.active()
        self.db.add_command(
            active.id if active else None,
            res.vehicle,
            res.command,
            res.result,
            res.result_code,
            res.attempts,
            res.latency_s,
        )

    def _on_transition(self, mission: Mission) -> None:
        assert self.db is not None
        save_mission(self.db, mission)
        done = self._history_len.get(mission.id, 0)
        for tr in mission.record.history[done:]:
            self.db.add_transition(
                mission.id, tr.t_s, tr.action, tr.from_state.value, tr.to_state.value, tr.reason
            )
        self._history_len[mission.id] = len(mission.record.history)

"""The control-center process as one object: link + missions + tracks (+ API and 3D view).

`swarmgcs gcs`, `swarmgcs demo` and the mavlink engine of `swarmgcs run` all build one of
these, so the same composition is what gets tested.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.config.scenario import Scenario
from gcs.domain.mission import MissionState, Transition
from gcs.link.transport import Address
from gcs.services.control_center import ControlCenter
from gcs.services.mission_sink import RecoveryInfo
from gcs.services.missions import MissionManager
from gcs.services.recorder import Recorder
from gcs.services.tracks import TrackRecorder
from gcs.store.db import MissionDB

log = logging.getLogger(__name__)

TruthSource = Callable[[], list[dict[str, Any]]]


@dataclass
class RuntimeOptions:
    """Where things listen; None disables a face."""

    listen: Address | None = None
    http: Address | None = None
    viser_port: int | None = None
    api_token: str | None = None
    token_file: str = "~/.config/swarmgcs/api.token"
    data_dir: str | Path | None = None  # mission database + .tlog files; None: nothing kept
    recover: bool = True  # resume missions a previous control center left active
    passive: bool = False  # listen only (replay): no heartbeats, commands or time sync
    extra: dict[str, Any] = field(default_factory=dict)


class GcsRuntime:
    """Owns the control center and everything that sits on its fleet store."""

    def __init__(self, scenario: Scenario, options: RuntimeOptions | None = None) -> None:
        self.scenario = scenario
        self.options = options or RuntimeOptions()
        self.cc = ControlCenter(scenario, listen=self.options.listen, passive=self.options.passive)
        self.missions = MissionManager(self.cc)
        self.tracks = TrackRecorder(self.cc.store, self.cc.clock)
        self.truth: TruthSource | None = None
        self._stoppers: list[Callable[[], Any]] = []
        self.db: MissionDB | None = None
        self.recorder: Recorder | None = None
        self.recovery_report: list[str] = []

    async def start(self) -> GcsRuntime:
        """Start the link and the recorders; adopt missions a crashed predecessor left."""
        await self.cc.start()
        self.tracks.start()
        if self.options.data_dir is not None:
            data = Path(self.options.data_dir).expanduser()
            self.db = MissionDB(data / "swarmgcs.sqlite")
            self.recorder = Recorder(self.cc, self.missions, self.db, data / "tlogs")
            self.recorder.attach()
            if self.options.recover:
                self._recover()
        return self

    def _recover(self) -> None:
        db = self.db
        assert db is not None and self.recorder is not None
        rows = db.active_missions()
        if not rows:
            return

        def load(mid: str) -> RecoveryInfo:
            row = db.mission(mid)
            assert row is not None
            return RecoveryInfo(
                started_wall=row["started_wall"],
                time_scale=row["time_scale"],
                paused_total_s=row["paused_total_s"],
                paused_at_wall=row["paused_at_wall"],
                metrics=db.metrics(mid),
                observations=db.observations(mid),
                detections=[json.loads(d["json"]) for d in db.detections(mid)],
            )

        def mark_failed(row: dict[str, Any], reason: str) -> None:
            db.save_mission(
                row["id"], row["scenario"], row["kind"], MissionState.FAILED.value, row["seed"],
                row["scenario_json"], row["time_scale"], reason=reason,
            )  # fmt: skip
            db.add_transition(
                row["id"], self.cc.clock.now_s(), "fail", row["state"], "failed", reason
            )

        self.recovery_report = self.missions.recover(rows, load, mark_failed)
        for mid, mission in self.missions.missions.items():
            old = [
                Transition(
                    t["t_s"],
                    t["action"],
                    MissionState(t["from_state"]),
                    MissionState(t["to_state"]),
                    t["reason"] or "",
                )
                for t in db.transitions(mid)
            ]
            mission.record.history[:0] = old
            self.recorder.mark_recorded(mission)
        for line in self.recovery_report:
            log.warning("recovery: %s", line)

    def add_stopper(self, stop: Callable[[], Any]) -> None:
        """Register a face's shutdown (called in reverse order at stop)."""
        self._stoppers.append(stop)

    async def stop(self) -> None:
        """Stop faces, recorders and the link."""
        for stop in reversed(self._stoppers):
            result = stop()
            if hasattr(result, "__await__"):
                await result
        self._stoppers.clear()
        await self.tracks.stop()
        for mission in self.missions.list():
            if mission.program is not None and mission.task is not None and not mission.task.done():
                mission.task.cancel()
        await self.cc.stop()
        if self.recorder is not None:
            self.recorder.close()
        if self.db is not None:
            self.db.close()

    async def __aenter__(self) -> GcsRuntime:
        return await self.start()

    async def __aexit__(self, *exc: object) -> None:
        await self.stop()

"""Mission database: SQLite in WAL mode, one committed transaction per fact, as it happens.

What lands here survives a SIGKILL of the control center the moment the write returns
(WAL + synchronous=NORMAL: the commit is in the log file; only an OS crash could lose the
last transactions). Facts: missions and their state transitions, every command with its
ACK, fleet events, declared detections, metric samples, and the search observations (so a
restarted control center can rebuild the search map exactly).
"""

from __future__ import annotations

import json
import sqlite3
import threading
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from gcs.domain.jsonable import jsonable

SCHEMA = """
CREATE TABLE IF NOT EXISTS missions(
    id TEXT PRIMARY KEY, scenario TEXT NOT NULL, kind TEXT NOT NULL, state TEXT NOT NULL,
    seed INTEGER NOT NULL, created_s REAL, started_s REAL, ended_s REAL, reason TEXT,
    scenario_json TEXT NOT NULL, started_wall REAL, time_scale REAL NOT NULL,
    paused_total_s REAL NOT NULL DEFAULT 0, paused_at_wall REAL, updated_wall REAL);
CREATE TABLE IF NOT EXISTS transitions(
    mission_id TEXT NOT NULL, t_s REAL, wall REAL, action TEXT, from_state TEXT,
    to_state TEXT, reason TEXT);
CREATE TABLE IF NOT EXISTS commands(
    wall REAL, mission_id TEXT, vehicle TEXT, command TEXT, result TEXT, result_code INTEGER,
    attempts INTEGER, latency_s REAL);
CREATE TABLE IF NOT EXISTS events(wall REAL, t_s REAL, kind TEXT, vehicle TEXT, detail TEXT);
CREATE TABLE IF NOT EXISTS detections(
    mission_id TEXT NOT NULL, t_s REAL, det_id INTEGER, cell INTEGER, north_m REAL,
    east_m REAL, probability REAL, json TEXT);
CREATE TABLE IF NOT EXISTS metrics(mission_id TEXT NOT NULL, t_s REAL, json TEXT);
CREATE TABLE IF NOT EXISTS observations(
    mission_id TEXT NOT NULL, vehicle INTEGER, t_s REAL, north_m REAL, east_m REAL,
    cells BLOB, detected BLOB);
CREATE INDEX IF NOT EXISTS obs_mission ON observations(mission_id);
CREATE INDEX IF NOT EXISTS metrics_mission ON metrics(mission_id);
"""

ACTIVE_STATES = ("running", "paused")


def _json(value: Any) -> str:
    return json.dumps(jsonable(value, keep_nonfinite=True), allow_nan=True)


class MissionDB:
    """Thread-safe (one connection, one lock); every write is its own committed transaction."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path).expanduser()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._conn = sqlite3.connect(self.path, isolation_level=None, check_same_thread=False)
        self._conn.row_factory = sqlite3.Row
        self._lock = threading.Lock()
        with self._lock:
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=NORMAL")
            self._conn.executescript(SCHEMA)
        self.writes = 0

    def close(self) -> None:
        """Checkpoint and close."""
        with self._lock:
            self._conn.close()

    def _write(self, sql: str, params: Iterable[Any]) -> None:
        with self._lock:
            self._conn.execute(sql, tuple(params))
            self.writes += 1

    def _read(self, sql: str, params: Iterable[Any] = ()) -> list[sqlite3.Row]:
        with self._lock:
            return list(self._conn.execute(sql, tuple(params)))

    # -- missions ------------------------------------------------------------------------------
    def save_mission(
        self,
        mission_id: str,
        scenario: str,
        kind: str,
        state: str,
        seed: int,
        scenario_json: str,
        time_scale: float,
        created_s: float | None = None,
        started_s: float | None = None,
        ended_s: float | None = None,
        reason: str = "",
        started_wall: float | None = None,
        paused_total_s: float = 0.0,
        paused_at_wall: float | None = None,
    ) -> None:
        """Insert or update a mission row (the whole row: state changes are rare)."""
        self._write(
            """INSERT INTO missions(id, scenario, kind, state, seed, created_s, started_s, ended_s,
                   reason, scenario_json, started_wall, time_scale, paused_total_s,
                   paused_at_wall, updated_wall)
               VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)
               ON CONFLICT(id) DO UPDATE SET state=excluded.state, started_s=excluded.started_s,
                   ended_s=excluded.ended_s, reason=excluded.reason,
                   started_wall=excluded.started_wall, paused_total_s=excluded.paused_total_s,
                   paused_at_wall=excluded.paused_at_wall, updated_wall=excluded.updated_wall""",
            (
                mission_id, scenario, kind, state, int(seed), created_s, started_s, ended_s,
                reason, scenario_json, started_wall, float(time_scale), float(paused_total_s),
                paused_at_wall, time.time(),
            ),
        )  # fmt: skip

    def add_transition(
        self, mission_id: str, t_s: float, action: str, from_state: str, to_state: str, reason: str
    ) -> None:
        """One state change."""
        self._write(
            "INSERT INTO transitions VALUES(?,?,?,?,?,?,?)",
            (mission_id, t_s, time.time(), action, from_state, to_state, reason),
        )

    def missions(self) -> list[dict[str, Any]]:
        """Every mission row, oldest first."""
        return [dict(r) for r in self._read("SELECT * FROM missions ORDER BY rowid")]

    def mission(self, mission_id: str) -> dict[str, Any] | None:
        """One mission row."""
        rows = self._read("SELECT * FROM missions WHERE id=?", (mission_id,))
        return dict(rows[0]) if rows else None

    def active_missions(self) -> list[dict[str, Any]]:
        """Missions that were running or paused when the last control center stopped."""
        return [m for m in self.missions() if m["state"] in ACTIVE_STATES]

    def transitions(self, mission_id: str) -> list[dict[str, Any]]:
        """A mission's state changes in order."""
        q = "SELECT * FROM transitions WHERE mission_id=? ORDER BY rowid"
        return [dict(r) for r in self._read(q, (mission_id,))]

    # -- facts -----------------------------------------------------------------------------------
    def add_command(
        self,
        mission_id: str | None,
        vehicle: str,
        command: str,
        result: str,
        result_code: int | None,
        attempts: int,
        latency_s: float | None,
    ) -> None:
        """A command and what came back."""
        self._write(
            "INSERT INTO commands VALUES(?,?,?,?,?,?,?,?)",
            (time.time(), mission_id, vehicle, command, result, result_code, attempts, latency_s),
        )

    def commands(self, mission_id: str | None = None) -> list[dict[str, Any]]:
        """Commands (of one mission, or all)."""
        if mission_id is None:
            return [dict(r) for r in self._read("SELECT * FROM commands ORDER BY rowid")]
        q = "SELECT * FROM commands WHERE mission_id=? ORDER BY rowid"
        return [dict(r) for r in self._read(q, (mission_id,))]

    def add_event(self, t_s: float, kind: str, vehicle: str, detail: str) -> None:
        """A fleet event (discovered, lost, found, duplicate, rebooted, status text)."""
        self._write(
            "INSERT INTO events VALUES(?,?,?,?,?)", (time.time(), t_s, kind, vehicle, detail)
        )

    def events(self) -> list[dict[str, Any]]:
        """All fleet events."""
        return [dict(r) for r in self._read("SELECT * FROM events ORDER BY rowid")]

    def add_detection(self, mission_id: str, t_s: float, det: dict[str, Any]) -> None:
        """A detection the search map declared."""
        pos = det.get("pos_ne_m", (None, None))
        self._write(
            "INSERT INTO detections VALUES(?,?,?,?,?,?,?,?)",
            (
                mission_id, t_s, det.get("id"), det.get("cell"), pos[0], pos[1],
                det.get("probability"), _json(det),
            ),
        )  # fmt: skip

    def detections(self, mission_id: str) -> list[dict[str, Any]]:
        """Declared detections of a mission, in order."""
        q = "SELECT * FROM detections WHERE mission_id=? ORDER BY rowid"
        return [dict(r) for r in self._read(q, (mission_id,))]

    def add_metrics(self, mission_id: str, t_s: float, sample: dict[str, Any]) -> None:
        """One metrics sample."""
        self._write("INSERT INTO metrics VALUES(?,?,?)", (mission_id, t_s, _json(sample)))

    def metrics(self, mission_id: str) -> list[dict[str, Any]]:
        """A mission's metric samples (decoded), in order."""
        q = "SELECT json FROM metrics WHERE mission_id=? ORDER BY rowid"
        return [json.loads(r["json"]) for r in self._read(q, (mission_id,))]

    def add_observation(
        self,
        mission_id: str,
        vehicle: int,
        t_s: float,
        pos_ne_m: tuple[float, float],
        cells: np.ndarray,
        detected: np.ndarray,
    ) -> None:
        """One search observation, exactly as ingested."""
        self._write(
            "INSERT INTO observations VALUES(?,?,?,?,?,?,?)",
            (
                mission_id, int(vehicle), float(t_s), float(pos_ne_m[0]), float(pos_ne_m[1]),
                np.asarray(cells, dtype=np.int64).tobytes(),
                np.asarray(detected, dtype=bool).astype(np.uint8).tobytes(),
            ),
        )  # fmt: skip

    def observations(
        self, mission_id: str
    ) -> list[tuple[int, float, tuple[float, float], np.ndarray, np.ndarray]]:
        """(vehicle, t_s, pos_ne_m, cells, detected) in ingestion order."""
        q = "SELECT * FROM observations WHERE mission_id=? ORDER BY rowid"
        out = []
        for r in self._read(q, (mission_id,)):
            cells = np.frombuffer(r["cells"], dtype=np.int64)
            det = np.frombuffer(r["detected"], dtype=np.uint8).astype(bool)
            out.append((r["vehicle"], r["t_s"], (r["north_m"], r["east_m"]), cells, det))
        return out

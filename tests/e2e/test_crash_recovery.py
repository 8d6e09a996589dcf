"""SIGKILL the control center mid-mission: nothing acknowledged is lost, and it resumes.

The fleet keeps flying in its own process while the control center is dead (the vehicles'
GCS-loss failsafe holds them); the restarted control center finds the mission in its
database, re-adopts the fleet, and finishes the mission on the same mission clock.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.engines.fleet_process import FleetProcess
from tests.conftest import free_udp_port

TS = 5.0
DURATION_S = 150.0


def _gcs(port: int, data: Path, log: Path, start: bool) -> subprocess.Popen[bytes]:
    args = [
        sys.executable, "-m", "gcs.cli", "gcs", "heterogeneous",
        "--listen", f"127.0.0.1:{port}", "--data-dir", str(data),
        "--no-http", "--no-viser", "--status-every", "5",
        "--set", f"time_scale={TS}", "--set", f"duration_s={DURATION_S}",
    ]  # fmt: skip
    if start:
        args.append("--start-mission")
    out = open(log, "ab")  # noqa: SIM115 - the child owns it
    return subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT)


def _query(db: Path, sql: str) -> list[tuple]:
    if not db.exists():
        return []
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
        try:
            return list(conn.execute(sql))
        except sqlite3.OperationalError:
            return []


def _wait(pred, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


@pytest.mark.slow
def test_sigkill_mid_mission_loses_nothing_and_resumes(tmp_path: Path) -> None:
    port = free_udp_port()
    data = tmp_path / "data"
    db = data / "swarmgcs.sqlite"
    log = tmp_path / "gcs.log"
    with FleetProcess("heterogeneous", ("127.0.0.1", port), overrides=[f"time_scale={TS}"]):
        gcs = _gcs(port, data, log, start=True)
        try:
            _wait(
                lambda: (
                    _query(db, "SELECT count(*) FROM metrics")[0][0] >= 8
                    if _query(db, "SELECT count(*) FROM metrics")
                    else False
                ),
                90,
                "metrics",
            )
            time.sleep(0.5)
            gcs.send_signal(signal.SIGKILL)
            gcs.wait(10)
        finally:
            if gcs.poll() is None:
                gcs.kill()
        # what was acknowledged before the kill is all there
        mission = _query(db, "SELECT id, state, started_wall FROM missions")
        assert len(mission) == 1 and mission[0][1] == "running"
        mid = mission[0][0]
        n_metrics = _query(db, "SELECT count(*) FROM metrics")[0][0]
        cmds = _query(db, "SELECT command, result FROM commands WHERE mission_id IS NOT NULL")
        assert ("COMPONENT_ARM_DISARM", "ACCEPTED") in cmds and ("DO_SET_MODE", "ACCEPTED") in cmds
        t_before = max(r[0] for r in _query(db, "SELECT t_s FROM metrics"))
        assert n_metrics >= 8

        gcs = _gcs(port, data, log, start=False)
        try:
            _wait(
                lambda: (
                    _query(db, f"SELECT state FROM missions WHERE id='{mid}'")[0][0] == "completed"
                ),
                120,
                "the resumed mission to complete",
            )
        finally:
            gcs.send_signal(signal.SIGTERM)
            try:
                gcs.wait(20)
            except subprocess.TimeoutExpired:
                gcs.kill()
    text = log.read_text(errors="replace")
    assert "recovery: " + mid + ": resumed running" in text
    rows = _query(db, f"SELECT t_s FROM metrics WHERE mission_id='{mid}' ORDER BY rowid")
    ts = [r[0] for r in rows]
    assert len(ts) > n_metrics
    # the same mission clock: samples after the restart continue past the last one before it
    after = ts[n_metrics:]
    assert min(after) > t_before
    assert max(ts) >= DURATION_S - 2.0
    actions = [
        r[0]
        for r in _query(
            db, f"SELECT action FROM transitions WHERE mission_id='{mid}' ORDER BY rowid"
        )
    ]
    assert actions == ["start", "complete"]
    assert os.path.getsize(db) > 0

"""SIGKILL the control center mid-mission: nothing acknowledged is lost, and it resumes.

The fleet keeps flying in its own process while the control center is dead (the vehicles'
GCS-loss failsafe holds them); the restarted control center finds the mission in its
database, re-adopts the fleet, and finishes the mission on the same mission clock. A search
mission also rebuilds its extended search map from the recorded observations.
"""

from __future__ import annotations

import itertools
import json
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
from tests.e2e import X40

TS = 5.0
DURATION_S = 150.0


def _gcs(
    port: int,
    data: Path,
    log: Path,
    start: bool,
    scenario: str = "heterogeneous",
    overrides: tuple[str, ...] = (f"time_scale={TS}", f"duration_s={DURATION_S}"),
) -> subprocess.Popen[bytes]:
    args = [
        sys.executable, "-m", "gcs.apps.cli", "gcs", scenario,
        "--listen", f"127.0.0.1:{port}", "--data-dir", str(data),
        "--no-http", "--no-viser", "--status-every", "5",
    ]  # fmt: skip
    for o in overrides:
        args += ["--set", o]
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


def _wait_completed(db: Path, mid: str, timeout_s: float) -> None:
    _wait(
        lambda: _query(db, f"SELECT state FROM missions WHERE id='{mid}'")[0][0] == "completed",
        timeout_s,
        f"the resumed mission {mid} to complete",
    )


def _stop(gcs: subprocess.Popen[bytes]) -> None:
    gcs.send_signal(signal.SIGTERM)
    try:
        gcs.wait(20)
    except subprocess.TimeoutExpired:
        gcs.kill()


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
            _wait_completed(db, mid, 120)
        finally:
            _stop(gcs)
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


SEARCH_S = 1200.0


@pytest.mark.slow
def test_sigkill_mid_search_rebuilds_the_map_and_finishes(tmp_path: Path) -> None:
    """The search map lives only in the planner: after a SIGKILL the restarted control center
    rebuilds it from the observations it had recorded, so coverage and the declared targets
    carry on from where they were instead of starting over."""
    port = free_udp_port()
    data = tmp_path / "data"
    db = data / "swarmgcs.sqlite"
    log = tmp_path / "gcs.log"
    overrides = (*X40, f"duration_s={SEARCH_S}")

    def t_max() -> float:
        rows = _query(db, "SELECT max(t_s) FROM metrics")
        return float(rows[0][0]) if rows and rows[0][0] is not None else -1.0

    def n_det() -> int:
        rows = _query(db, "SELECT count(*) FROM detections")
        return int(rows[0][0]) if rows else 0

    with FleetProcess("search", ("127.0.0.1", port), overrides=list(X40)):
        gcs = _gcs(port, data, log, True, "search", overrides)
        try:
            # past the first two targets of the paper scenario (T2 ~285 s, T4 ~360 s)
            _wait(lambda: t_max() >= 450.0 and n_det() >= 1, 120, "a search with a detection")
            gcs.send_signal(signal.SIGKILL)
            gcs.wait(10)
        finally:
            if gcs.poll() is None:
                gcs.kill()
        mid = _query(db, "SELECT id, state FROM missions")[0][0]
        before = [json.loads(r[0]) for r in _query(db, "SELECT json FROM metrics ORDER BY rowid")]
        n_obs = _query(db, "SELECT count(*) FROM observations")[0][0]
        det_before = _query(db, "SELECT det_id, cell FROM detections ORDER BY rowid")
        assert n_obs > 100 and det_before
        cov_before = before[-1]["coverage_fraction"]
        assert cov_before > 0.05  # ~0.1 at 450 s (bound 0.8 km^2/s: 0.14)

        gcs = _gcs(port, data, log, False, "search", overrides)
        try:
            _wait_completed(db, mid, 150)
        finally:
            _stop(gcs)
    assert f"recovery: {mid}: resumed running" in log.read_text(errors="replace")
    rows = [json.loads(r[0]) for r in _query(db, "SELECT json FROM metrics ORDER BY rowid")]
    after = rows[len(before) :]
    assert after and min(r["t_s"] for r in after) > before[-1]["t_s"]
    # the map was rebuilt: the first sample after the restart covers at least what the last one
    # before it did (a fresh map would read a few percent), and coverage never drops after
    cov = [r["coverage_fraction"] for r in after]
    assert cov[0] >= cov_before - 1e-9
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(cov))
    assert max(r["t_s"] for r in rows) >= SEARCH_S - 12.0
    # what was declared before the kill is kept; the rebuilt map knows those targets (rows
    # are declarations and updates), so a new id is never a target declared before the kill
    det_after = _query(db, "SELECT det_id, cell FROM detections ORDER BY rowid")
    assert det_after[: len(det_before)] == det_before
    known = {d: c for d, c in det_before}
    for d, c in det_after[len(det_before) :]:
        if d in known:
            continue
        near = [
            k for k, kc in known.items() if abs(kc // 100 - c // 100) + abs(kc % 100 - c % 100) <= 4
        ]
        assert not near, f"detection {d} at cell {c} re-declares {near}: {det_after}"
    actions = [
        r[0]
        for r in _query(
            db, f"SELECT action FROM transitions WHERE mission_id='{mid}' ORDER BY rowid"
        )
    ]
    assert actions == ["start", "complete"]

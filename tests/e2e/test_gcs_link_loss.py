"""The control center's link dies mid-mission: vehicles fail safe, then resume under control.

The control center process is frozen (SIGSTOP) longer than the scenario's GCS-loss timeout:
rovers hold and UAVs loiter (ArduPilot's FS_GCS_TIMEOUT behaviour); when it thaws (SIGCONT)
its heartbeats return and the vehicles go back to the mode they were in (OFFBOARD) and the
mission carries on to completion.
"""

from __future__ import annotations

import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.domain import px4_modes
from gcs.engines.fleet_process import FleetProcess
from tests.conftest import free_udp_port
from vehicles_sim.truth_log import read_truth

TS = 5.0
HOLD = px4_modes.encode(px4_modes.Px4Main.AUTO, px4_modes.Px4AutoSub.LOITER)
OFFBOARD = px4_modes.encode(px4_modes.Px4Main.OFFBOARD)


def _wait_vehicle_time(truth: Path, t_s: float, timeout_s: float = 120.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        rows = read_truth(truth)[1]
        if rows and rows[-1]["t_s"] >= t_s:
            return
        time.sleep(0.1)
    raise AssertionError(f"the fleet never reached t = {t_s:.1f} s")


@pytest.mark.slow
def test_vehicles_fail_safe_and_resume(tmp_path: Path) -> None:
    port = free_udp_port()
    truth = tmp_path / "truth.jsonl"
    db = tmp_path / "data" / "swarmgcs.sqlite"
    common = ["--set", f"time_scale={TS}", "--set", "duration_s=120"]
    fleet = FleetProcess(
        "heterogeneous",
        ("127.0.0.1", port),
        overrides=[f"time_scale={TS}", "duration_s=120"],
        extra_args=["--truth-log", str(truth)],
    ).start()
    gcs = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "gcs.apps.cli",
            "gcs",
            "heterogeneous",
            "--listen",
            f"127.0.0.1:{port}",
            "--data-dir",
            str(tmp_path / "data"),
            "--no-http",
            "--no-viser",
            "--start-mission",
            *common,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            _, rows = read_truth(truth) if truth.exists() else ({}, [])
            if rows and all(m == OFFBOARD for m in rows[-1].get("ugv_mode", [0])):
                break
            time.sleep(0.2)
        else:
            raise AssertionError("the mission never took the rovers")
        _wait_vehicle_time(truth, read_truth(truth)[1][-1]["t_s"] + 10.0)
        gcs.send_signal(signal.SIGSTOP)
        frozen_at = read_truth(truth)[1][-1]["t_s"]
        # 15 s of vehicle time > the 5 s GCS-loss timeout (paced by the fleet, not the wall)
        _wait_vehicle_time(truth, frozen_at + 15.0)
        gcs.send_signal(signal.SIGCONT)
        thawed_at = read_truth(truth)[1][-1]["t_s"]
        _wait_vehicle_time(truth, thawed_at + 15.0)
        _, rows = read_truth(truth)
        during = [r for r in rows if frozen_at + 7.0 <= r["t_s"] <= thawed_at]
        after = [r for r in rows if r["t_s"] >= thawed_at + 10.0]
        assert during and after, (frozen_at, thawed_at, rows[-1]["t_s"])
        assert all(m == HOLD for r in during for m in r["ugv_mode"] + r["uav_mode"])
        assert all(m == OFFBOARD for m in after[-1]["ugv_mode"] + after[-1]["uav_mode"])
        deadline = time.monotonic() + 120
        state = None
        while time.monotonic() < deadline:
            with sqlite3.connect(db) as conn:
                state = conn.execute("SELECT state FROM missions").fetchone()[0]
            if state in ("completed", "failed", "aborted"):
                break
            time.sleep(0.5)
        assert state == "completed"
    finally:
        if gcs.poll() is None:
            gcs.send_signal(signal.SIGCONT)
            gcs.send_signal(signal.SIGTERM)
            try:
                gcs.wait(20)
            except subprocess.TimeoutExpired:
                gcs.kill()
        fleet.stop()

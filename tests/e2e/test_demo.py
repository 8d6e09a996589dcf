"""`swarmgcs demo`, the README's main command: it starts everything, serves the faces while the
mission runs, and stops cleanly (mission end, or Ctrl-C).

The real command line in a subprocess, on free ports, time-scaled; the default scenario is the
search of section 6.3.
"""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from tests.conftest import free_tcp_port

pytestmark = pytest.mark.slow

FAST = [
    "sim.offboard_loss_s=10",
    "link.gcs_failsafe_timeout_s=40",
    "link.heartbeat_timeout_s=40",
    "sim.physics_hz=10",
]


def _start(tmp_path: Path, args: list[str]) -> tuple[subprocess.Popen[str], int]:
    http = free_tcp_port()
    cmd = [sys.executable, "-m", "gcs.cli", "demo", *args]
    cmd += ["--http", f"127.0.0.1:{http}", "--viser-port", str(free_tcp_port())]
    cmd += ["--log-dir", str(tmp_path / "demo")]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path
    )
    return proc, http


def _read_until(proc: subprocess.Popen[str], marker: str, timeout_s: float) -> str:
    assert proc.stdout is not None
    out = ""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        out += line
        if marker in line:
            return out
    raise AssertionError(f"{marker!r} not printed; output so far:\n{out[-3000:]}")


def _get(url: str) -> dict:
    with urllib.request.urlopen(url, timeout=10) as resp:
        return json.loads(resp.read())


def test_demo_runs_the_search_serves_the_faces_and_exits_after_the_mission(
    tmp_path: Path,
) -> None:
    sets = [a for s in ["duration_s=200", *FAST] for a in ("--set", s)]
    proc, http = _start(tmp_path, ["--time-scale", "40", "--exit-after-mission", *sets])
    try:
        head = _read_until(proc, "Ctrl-C stops everything.", 60.0)
        assert "swarmgcs demo: search" in head
        assert f"http://127.0.0.1:{http}/" in head
        # the faces answer while the mission runs: the fleet is there
        deadline = time.monotonic() + 30.0
        vehicles: list = []
        while time.monotonic() < deadline and len(vehicles) < 4:
            vehicles = _get(f"http://127.0.0.1:{http}/api/v1/vehicles")["vehicles"]
            time.sleep(0.5)
        assert len(vehicles) == 4
        rest, _ = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest[-3000:]
    assert "swarmgcs demo: stopped" in rest


def test_demo_stops_everything_on_ctrl_c(tmp_path: Path) -> None:
    proc, http = _start(tmp_path, ["heterogeneous", "--time-scale", "2"])
    try:
        _read_until(proc, "Ctrl-C stops everything.", 60.0)
        assert _get(f"http://127.0.0.1:{http}/api/v1/health")
        time.sleep(3.0)
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest[-3000:]
    assert "swarmgcs demo: stopped" in rest
    # nothing left listening: the port can be bound again (SO_REUSEADDR: connections of the
    # health check may linger in TIME_WAIT; only a live listener would refuse the bind)
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", http))
        s.listen()

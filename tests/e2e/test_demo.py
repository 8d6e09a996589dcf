"""`swarmgcs demo`, the README's main command: it starts everything, serves the faces while the
mission runs, and stops cleanly (mission end, or Ctrl-C).

The real command line in a subprocess, on free ports, time-scaled; the default scenario is the
search of section 6.3.
"""

from __future__ import annotations

import contextlib
import json
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.conftest import free_tcp_port
from tests.e2e import X40

pytestmark = pytest.mark.slow


@contextlib.contextmanager
def _demo(tmp_path: Path, args: list[str]) -> Iterator[tuple[subprocess.Popen[str], int]]:
    """`swarmgcs demo ARGS` on free ports; killed on the way out if still running."""
    http = free_tcp_port()
    cmd = [sys.executable, "-m", "gcs.apps.cli", "demo", *args]
    cmd += ["--http", f"127.0.0.1:{http}", "--viser-port", str(free_tcp_port())]
    cmd += ["--log-dir", str(tmp_path / "demo")]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path
    )
    try:
        yield proc, http
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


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
    # the time scale goes through the demo's own --time-scale option
    sets = [x for s in X40 if not s.startswith("time_scale") for x in ("--set", s)]
    sets += ["--set", "duration_s=200"]
    with _demo(tmp_path, ["--time-scale", "40", "--exit-after-mission", *sets]) as (proc, http):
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
    assert proc.returncode == 0, rest[-3000:]
    assert "swarmgcs demo: stopped" in rest


def test_demo_stops_everything_on_ctrl_c(tmp_path: Path) -> None:
    with _demo(tmp_path, ["heterogeneous", "--time-scale", "2"]) as (proc, http):
        _read_until(proc, "Ctrl-C stops everything.", 60.0)
        assert _get(f"http://127.0.0.1:{http}/api/v1/health")
        time.sleep(3.0)
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60)
    assert proc.returncode == 0, rest[-3000:]
    assert "swarmgcs demo: stopped" in rest
    # nothing left listening: the port can be bound again (SO_REUSEADDR: connections of the
    # health check may linger in TIME_WAIT; only a live listener would refuse the bind)
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", http))
        s.listen()


def test_a_first_run_shows_the_mission_progressing(tmp_path: Path) -> None:
    """The default demo (the two-hour search at its [demo] time scale) prints a progress line
    whose mission time advances, well within a first user's patience."""
    start = time.monotonic()
    pattern = re.compile(r"(\d+)/7200 s mission time")
    seen: list[tuple[float, float]] = []  # (wall s, mission s)
    with _demo(tmp_path, []) as (proc, _http):
        while not seen or seen[-1][1] - seen[0][1] < 60.0:
            out = _read_until(proc, "s mission time", 60.0)
            t = float(pattern.findall(out)[-1])
            if t > 0.0:
                seen.append((time.monotonic() - start, t))
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=60)
    assert "x12" in out
    first_wall = seen[0][0]
    rate = (seen[-1][1] - seen[0][1]) / (seen[-1][0] - seen[0][0])
    print(f"mission time first shown after {first_wall:.1f} s of wall clock; x{rate:.1f}")
    assert first_wall < 60.0
    assert rate > 4.0  # the [demo] time scale (x12), give or take a loaded machine

"""The simulator as a process: `python -m gcs.apps.cli sim` serves, SIGTERM stops, restarts."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.contract.conftest import RawGcs

ROOT = Path(__file__).resolve().parents[2]


def _start(port: int) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "gcs.apps.cli", "sim", "heterogeneous", "--gcs", f"127.0.0.1:{port}",
         "--time-scale", "2"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def test_sim_process_serves_stops_on_sigterm_and_restarts() -> None:
    gcs = RawGcs()
    try:
        for round_ in range(2):
            since = time.monotonic()
            proc = _start(gcs.addr[1])
            try:
                deadline = time.monotonic() + 20
                ids: set[int] = set()
                while time.monotonic() < deadline and len(ids) < 16:
                    ids = {m.get_srcSystem() for m in gcs.received("HEARTBEAT", since=since)}
                    time.sleep(0.05)
                assert ids == {*range(1, 7), *range(101, 111)}, (round_, ids)
                proc.send_signal(signal.SIGTERM)
                out, err = proc.communicate(timeout=10)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            assert proc.returncode == 0, err
            assert "stopped after" in out
            time.sleep(0.3)
            quiet = time.monotonic()
            time.sleep(0.5)
            assert gcs.received("HEARTBEAT", since=quiet) == []
    finally:
        gcs.close()


def test_bad_scenario_exits_2_with_one_line() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "gcs.apps.cli", "sim", "heterogeneous", "--set", "uav.count=-3"],
        cwd=ROOT, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "uav.count" in lines[0]

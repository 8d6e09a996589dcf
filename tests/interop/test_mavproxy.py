"""MAVProxy (driven through stdin, no GUI modules) arms a vehicle, downloads its parameters and
uploads a 3-waypoint mission that the vehicle then flies (checked from telemetry)."""

from __future__ import annotations

import shutil
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from gcs.domain.frames import GeoOrigin
from tests.contract.conftest import ROVER, RawGcs, scenario
from vehicles_sim.runner import SimRunner

pytestmark = pytest.mark.interop
MAVPROXY = shutil.which("mavproxy.py")
ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)
WAYPOINTS_NE_M = [(60.0, 0.0), (60.0, 60.0), (0.0, 60.0)]


def _free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _mission_file(path: Path) -> None:
    lines = ["QGC WPL 110"]
    for k, (n, e) in enumerate(WAYPOINTS_NE_M):
        lat, lon, _ = ORIGIN.ned_to_geodetic(n, e, 0.0)
        lines.append(f"{k}\t{int(k == 0)}\t3\t16\t0\t0\t0\t0\t{lat:.8f}\t{lon:.8f}\t0\t1")
    path.write_text("\n".join(lines) + "\n")


class Console:
    """A MAVProxy process whose stdout is collected line by line."""

    def __init__(self, api_port: int, cwd: Path) -> None:
        self.proc = subprocess.Popen(
            [MAVPROXY, f"--master=udpin:127.0.0.1:{api_port}", "--nowait",
             "--default-modules=wp,param,arm,mode,cmdlong,misc"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            cwd=cwd, bufsize=1,
        )  # fmt: skip
        self.lines: list[str] = []
        import threading

        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())

    def send(self, cmd: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(cmd + "\n")
        self.proc.stdin.flush()

    def wait_line(self, text: str, timeout_s: float = 15.0) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for line in list(self.lines):
                if text in line:
                    return line
            time.sleep(0.05)
        raise AssertionError(f"MAVProxy never printed {text!r}; last lines: {self.lines[-15:]}")

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.send("exit")
                self.proc.wait(5)
            except (OSError, subprocess.TimeoutExpired):
                self.proc.kill()
                self.proc.wait()


@pytest.mark.skipif(
    MAVPROXY is None, reason="mavproxy not installed (pip install --no-deps mavproxy)"
)
def test_mavproxy_arms_fetches_params_and_flies_a_mission(tmp_path: Path) -> None:
    gcs = RawGcs()
    api = _free_udp_port()
    _mission_file(tmp_path / "mission.txt")
    console = None
    try:
        sc = scenario(ugv={**ROVER, "speed_max_m_s": 30.0})
        with SimRunner(sc, gcs=gcs.addr, api_base_port=api, time_scale=4.0) as r:
            console = Console(api, tmp_path)
            console.wait_line("online system 101")
            console.send("param fetch")
            line = console.wait_line("Received ")
            assert f"Received {len(r.endpoint(0).params)} parameters" in line
            console.send("arm throttle")
            deadline = time.monotonic() + 10
            while not r.fleet("ugv").armed[0] and time.monotonic() < deadline:
                time.sleep(0.05)
            assert r.fleet("ugv").armed[0]
            console.send(f"wp load {tmp_path / 'mission.txt'}")
            console.wait_line("Sent all 3 waypoints")
            assert len(r.fleet("ugv").missions[0]) == 3
            since = time.monotonic()
            # MAVProxy 1.8.75's `mode MISSION` passes PX4's mode tuple where a float is expected
            # (its bug, it never reaches the wire), so set the PX4 mode with a raw command_long.
            console.send("long MAV_CMD_DO_SET_MODE 1 4 4")
            reached = set()
            deadline = time.monotonic() + 30
            while len(reached) < 3 and time.monotonic() < deadline:
                reached = {m.seq for m in gcs.received("MISSION_ITEM_REACHED", 101, since)}
                time.sleep(0.1)
            assert reached == {0, 1, 2}
            # telemetry passed near every waypoint, and the rover ended at the last one
            track = [
                ORIGIN.geodetic_to_ned(m.lat * 1e-7, m.lon * 1e-7, m.alt * 1e-3)[:2]
                for m in gcs.received("GLOBAL_POSITION_INT", 101, since)
            ]
            track = np.array(track)
            for wp in WAYPOINTS_NE_M:
                assert np.min(np.hypot(track[:, 0] - wp[0], track[:, 1] - wp[1])) < 3.0
            end = r.truth()["ugv"]["pos_ned_m"][0]
            assert np.hypot(end[0] - 0.0, end[1] - 60.0) < 3.0
    finally:
        if console is not None:
            console.close()
        gcs.close()

"""Operator commands always work: abort, pause, resume, hold, RTL and land over the REST API,
against a real fleet process and a real control-center process, in every mission state.

The regression this guards: aborting a running search answered HTTP 500 and left the mission
`running` (the search program's shutdown ran twice and its second pass raised).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from gcs.engines.fleet_process import FleetProcess
from tests.conftest import free_tcp_port, free_udp_port

pytestmark = pytest.mark.slow
TIMINGS = [
    "sim.offboard_loss_s=5",
    "link.gcs_failsafe_timeout_s=30",
    "link.heartbeat_timeout_s=30",
]


class Gcs:
    """`swarmgcs gcs SCENARIO` as a process with its API on a free loopback port."""

    def __init__(self, tmp: Path, scenario: str, udp: int, overrides: list[str]) -> None:
        self.http = free_tcp_port()
        token_file = tmp / "api.token"
        args = [
            sys.executable, "-m", "gcs.apps.cli", "gcs", scenario,
            "--listen", f"127.0.0.1:{udp}", "--http", f"127.0.0.1:{self.http}",
            "--no-viser", "--no-data", "--token-file", str(token_file),
            "--log-level", "WARNING", "--status-every", "1000",
        ]  # fmt: skip
        for o in overrides:
            args += ["--set", o]
        self.log = tmp / f"gcs-{scenario}.log"
        out = open(self.log, "ab")  # noqa: SIM115 - the child owns it
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, env=env)
        self.base = f"http://127.0.0.1:{self.http}/api/v1"
        wait_for(lambda: token_file.exists() and self._up(), 30, "the API")
        self.auth = {"Authorization": f"Bearer {token_file.read_text().strip()}"}

    def _up(self) -> bool:
        try:
            return httpx.get(f"{self.base}/health", timeout=2).status_code == 200
        except httpx.HTTPError:
            return False

    def get(self, path: str) -> Any:
        r = httpx.get(f"{self.base}{path}", timeout=10)
        assert r.status_code == 200, (path, r.status_code, r.text)
        return r.json()

    def post(self, path: str, body: dict | None = None) -> httpx.Response:
        return httpx.post(f"{self.base}{path}", json=body, headers=self.auth, timeout=30)

    def modes(self, kind: str | None = None) -> dict[str, str]:
        return {
            v["id"]: v["mode"]
            for v in self.get("/vehicles")["vehicles"]
            if kind is None or v["kind"] == kind
        }

    def stop(self) -> None:
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def wait_for(pred: Callable[[], bool], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


@contextmanager
def fleet_and_gcs(tmp: Path, scenario: str, overrides: list[str]) -> Iterator[Gcs]:
    udp = free_udp_port()
    with FleetProcess(scenario, ("127.0.0.1", udp), overrides=overrides,
                      log_path=tmp / "sim.log"):  # fmt: skip
        gcs = Gcs(tmp, scenario, udp, overrides)
        try:
            yield gcs
        finally:
            gcs.stop()


def start_mission(gcs: Gcs, scenario: str, overrides: list[str]) -> str:
    r = gcs.post("/missions", {"scenario": scenario, "overrides": overrides})
    assert r.status_code == 201, r.text
    mid = r.json()["id"]
    r = gcs.post(f"/missions/{mid}/start")
    assert r.status_code == 200, r.text
    return str(mid)


def all_in(gcs: Gcs, kind: str | None, modes: set[str]) -> Callable[[], bool]:
    def check() -> bool:
        got = gcs.modes(kind)
        return bool(got) and all(m in modes for m in got.values())

    return check


HOLDING = {"HOLD", "LOITER"}


def test_abort_a_running_search(tmp_path: Path) -> None:
    ov = ["time_scale=10", *TIMINGS]
    with fleet_and_gcs(tmp_path, "search", ov) as gcs:
        wait_for(lambda: len(gcs.modes("uav")) == 4, 30, "four UAVs")
        mid = start_mission(gcs, "search", [*ov, "duration_s=7200"])
        wait_for(all_in(gcs, "uav", {"OFFBOARD"}), 60, "the UAVs in OFFBOARD")
        r = gcs.post(f"/missions/{mid}/abort")
        assert r.status_code == 200, r.text
        assert r.json()["state"] == "aborted"
        assert "abort" in r.json()["reason"]
        wait_for(all_in(gcs, "uav", HOLDING), 15, "every UAV loitering")
        time.sleep(3.0)  # nothing re-engages OFFBOARD after the abort
        assert all_in(gcs, "uav", HOLDING)(), gcs.modes("uav")
        assert gcs.get(f"/missions/{mid}")["state"] == "aborted"
        # a terminal mission refuses further actions with 409, never 500
        for action in ("abort", "pause", "resume", "start"):
            assert gcs.post(f"/missions/{mid}/{action}").status_code == 409


def test_every_command_in_every_state_of_a_flocking_mission(tmp_path: Path) -> None:
    ov = ["time_scale=4", *TIMINGS]
    with fleet_and_gcs(tmp_path, "heterogeneous", ov) as gcs:
        wait_for(lambda: len(gcs.modes()) == 16, 30, "16 vehicles")
        # abort a created mission: nothing was commanded, it ends aborted
        r = gcs.post("/missions", {"scenario": "heterogeneous", "overrides": ov})
        created = r.json()["id"]
        r = gcs.post(f"/missions/{created}/abort")
        assert r.status_code == 200 and r.json()["state"] == "aborted"

        mid = start_mission(gcs, "heterogeneous", [*ov, "duration_s=600"])
        wait_for(all_in(gcs, None, {"OFFBOARD"}), 60, "the fleet in OFFBOARD")
        # pause: everything holds; resume: back to OFFBOARD
        assert gcs.post(f"/missions/{mid}/pause").json()["state"] == "paused"
        wait_for(all_in(gcs, None, HOLDING), 15, "the fleet holding after pause")
        assert gcs.post(f"/missions/{mid}/resume").json()["state"] == "running"
        wait_for(all_in(gcs, None, {"OFFBOARD"}), 15, "the fleet in OFFBOARD after resume")

        # the operator takes single vehicles back mid-mission: the program lets go of them
        vehicles = gcs.get("/vehicles")["vehicles"]
        ugv = next(v["id"] for v in vehicles if v["kind"] == "ugv")
        uavs = [v["id"] for v in vehicles if v["kind"] == "uav"]
        for vid, command, expect in ((ugv, "rtl", "RTL"), (uavs[0], "hold", "HOLD"),
                                     (uavs[1], "land", "LAND")):  # fmt: skip
            r = gcs.post(f"/vehicles/{vid}/commands", {"command": command})
            assert r.status_code == 200 and r.json()["accepted"] == 1, r.text
            wait_for(lambda v=vid, e=expect: gcs.modes()[v] == e, 10, f"{vid} in {expect}")
        time.sleep(3.0)  # the mission's OFFBOARD keeper must not take them back
        modes = gcs.modes()
        assert modes[ugv] == "RTL" and modes[uavs[0]] == "HOLD", modes
        assert modes[uavs[1]] in ("LAND", "HOLD"), modes
        assert gcs.get(f"/missions/{mid}")["state"] == "running"
        others = [v for v in modes if v not in (ugv, uavs[0], uavs[1])]
        assert all(modes[v] == "OFFBOARD" for v in others), modes

        # a group RTL for the whole fleet ends the mission (the fleet is the operator's now)
        r = gcs.post("/fleet/commands", {"command": "rtl"})
        assert r.status_code == 200, r.text
        wait_for(lambda: gcs.get(f"/missions/{mid}")["state"] == "aborted", 15, "mission ended")
        assert re.search("operator", gcs.get(f"/missions/{mid}")["reason"])
        wait_for(all_in(gcs, None, {"RTL", "LAND", "HOLD"}), 15, "the fleet returning")

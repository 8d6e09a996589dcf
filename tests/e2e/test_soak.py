"""Bounded soak: 30 simulated minutes at time_scale 20 with faults; memory flat, no data lost.

The heterogeneous mission runs over MAVLink with 10 % loss on every link, a rover that dies
and comes back, and a UAV radio blackout. The control center's resident memory must not
grow once warm, and every command acknowledged by a vehicle must be in the database.
"""

from __future__ import annotations

import asyncio
import os
import sqlite3
import time
from pathlib import Path

import psutil
import pytest

from gcs.config import load_scenario
from gcs.engines.fleet_process import FleetProcess
from gcs.services.runtime import GcsRuntime, RuntimeOptions

pytestmark = [pytest.mark.anyio, pytest.mark.slow, pytest.mark.timeout(900)]

TS = 20.0
DURATION_S = 1800.0


async def test_soak_30_simulated_minutes(tmp_path: Path) -> None:
    overrides = [
        f"time_scale={TS}",
        f"duration_s={DURATION_S}",
        # 25 Hz physics and 5 Hz telemetry keep x20 within one core for the simulator (at the
        # default 50 Hz the paper fleet costs ~1.4 ms a step: x14 at most); this test is about
        # stability under faults, not fidelity
        "sim.physics_hz=25",
        "sim.telemetry_hz=5",
        "network.loss=0.1",
        "faults=["
        '{kind="vehicle_down", vehicle_kind="ugv", index=2, start_s=300.0, duration_s=120.0},'
        '{kind="link_blackout", vehicle_kind="uav", index=1, start_s=900.0, duration_s=60.0}]',
    ]
    scenario = load_scenario("heterogeneous", overrides)
    data = tmp_path / "data"
    me = psutil.Process(os.getpid())
    rss: list[tuple[float, int]] = []
    async with GcsRuntime(scenario, RuntimeOptions(listen=("127.0.0.1", 0), data_dir=data)) as rt:
        port = rt.cc.addresses[0][1]
        with FleetProcess("heterogeneous", ("127.0.0.1", port), overrides=overrides):
            deadline = time.monotonic() + 60
            while len(rt.cc.store.records) < 16 and time.monotonic() < deadline:
                await asyncio.sleep(0.1)
            mission = rt.missions.create(scenario)
            await rt.missions.act(mission.id, "start")
            assert mission.task is not None
            while not mission.task.done():
                await asyncio.sleep(1.0)
                rss.append((mission.program.mission_time(), me.memory_info().rss))
            await rt.missions.wait(mission.id)
            assert mission.record.state.value == "completed", mission.record.reason
            acked = [r for r in rt.cc.commander.history if r.result_code is not None]
            taken = len(mission.program.recorder.samples)
    # memory: after warm-up (first quarter) the resident set grows by less than 25 MB
    warm = [m for t, m in rss if t >= DURATION_S / 4]
    assert len(warm) > 10
    growth_mb = (max(warm[len(warm) // 2 :]) - min(warm[: len(warm) // 4 + 1])) / 2**20
    assert growth_mb < 25.0, f"RSS grew {growth_mb:.1f} MB"
    # durability: every acknowledged command is in the database
    with sqlite3.connect(data / "swarmgcs.sqlite") as conn:
        rows = conn.execute(
            "SELECT count(*) FROM commands WHERE result_code IS NOT NULL"
        ).fetchone()[0]
        samples = conn.execute("SELECT count(*) FROM metrics").fetchone()[0]
        lost = conn.execute("SELECT count(*) FROM events WHERE kind='lost'").fetchone()[0]
    assert rows >= len(acked) > 50
    assert samples == taken > 100  # every metric sample the mission took is in the database
    assert lost >= 2  # the dead rover and the silent UAV were noticed

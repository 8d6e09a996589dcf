"""Record a real session's .tlog, read it with pymavlink's mavlogdump, replay it into a GCS."""

from __future__ import annotations

import asyncio
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.apps.replay import replay_into
from gcs.config import load_scenario
from gcs.domain.state import VehicleKind
from gcs.engines.fleet_process import FleetProcess
from gcs.services.runtime import GcsRuntime, RuntimeOptions

pytestmark = pytest.mark.anyio


async def test_record_then_replay(tmp_path: Path) -> None:
    ts = 5.0
    scenario = load_scenario("heterogeneous", [f"time_scale={ts}"])
    opts = RuntimeOptions(listen=("127.0.0.1", 0), data_dir=tmp_path / "data")
    async with GcsRuntime(scenario, opts) as rt:
        port = rt.cc.addresses[0][1]
        with FleetProcess("heterogeneous", ("127.0.0.1", port), overrides=[f"time_scale={ts}"]):
            deadline = time.monotonic() + 30
            while len(rt.cc.store.records) < 16 and time.monotonic() < deadline:
                await asyncio.sleep(0.05)
            await asyncio.sleep(1.5)
            recorded = {s.id: s.pos_ned_m for s in rt.cc.store.snapshot().values()}
    (tlog,) = list((tmp_path / "data" / "tlogs").glob("link0-*.tlog"))
    assert tlog.stat().st_size > 10_000

    tool = shutil.which("mavlogdump.py")
    assert tool is not None, "pymavlink's mavlogdump.py is not on PATH"
    out = subprocess.run(
        [sys.executable, tool, "--types", "HEARTBEAT", "--dialect", "common", str(tlog)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.count("HEARTBEAT") >= 16

    replay_opts = RuntimeOptions(listen=("127.0.0.1", 0), passive=True)
    async with GcsRuntime(scenario, replay_opts) as rt2:
        stats = await replay_into(rt2, [tlog], speed=20.0)
        snap = rt2.cc.store.snapshot()
        assert stats.frames > 1000 and stats.skipped_gcs > 0
        assert len(snap) == 16
        kinds = [s.kind for s in snap.values()]
        assert kinds.count(VehicleKind.UAV) == 6 and kinds.count(VehicleKind.UGV) == 10
        for vid, pos in recorded.items():
            got = snap[vid].pos_ned_m
            assert got is not None and pos is not None
            # the last positions replayed are the last ones recorded (UAVs move ~120 m/s)
            assert abs(got[0] - pos[0]) < 200 and abs(got[1] - pos[1]) < 200
        # passive: nothing was sent to anyone
        assert rt2.cc.transports[0].sent == 0

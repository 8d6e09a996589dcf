"""Past 250 vehicles the fleet spans several links (sysids are one byte) and still works."""

from __future__ import annotations

import asyncio
import socket
import time

import pytest

from gcs.config import load_scenario
from gcs.domain.state import VehicleKind
from gcs.engines.fleet_process import FleetProcess
from gcs.services.control_center import ControlCenter

pytestmark = pytest.mark.anyio


def _two_free_ports() -> int:
    for _ in range(50):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as a:
            a.bind(("127.0.0.1", 0))
            port = a.getsockname()[1]
            if port >= 65535:
                continue
            try:
                with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as b:
                    b.bind(("127.0.0.1", port + 1))
                    return port
            except OSError:
                continue
    raise RuntimeError("no two consecutive free UDP ports")


async def test_300_rovers_on_two_links() -> None:
    overrides = [
        'mission="none"',
        "ugv.count=300",
        "uav.count=0",
        'ugv.spawn={kind="grid", spacing_m=10.0}',
        "time_scale=2",
    ]
    scenario = load_scenario("scale", overrides)
    port = _two_free_ports()
    async with ControlCenter(scenario, listen=("127.0.0.1", port)) as cc:
        assert cc.n_links == 2 and [a[1] for a in cc.addresses] == [port, port + 1]
        with FleetProcess("scale", ("127.0.0.1", port), overrides=overrides):
            deadline = time.monotonic() + 60
            while len(cc.store.records) < 300 and time.monotonic() < deadline:
                await asyncio.sleep(0.1)
            snap = cc.store.snapshot()
            assert len(snap) == 300
            by_link = {0: 0, 1: 0}
            for vid, s in snap.items():
                by_link[vid.link] += 1
                assert s.kind == VehicleKind.UGV and not s.duplicate
            assert by_link == {0: 250, 1: 50}
            # commands reach vehicles on both links and come back acknowledged
            vids = sorted(snap, key=lambda v: (v.link, v.sysid))
            sample = [vids[0], vids[249], vids[250], vids[-1]]
            res = await cc.commander.arm(sample)
            assert all(r.ok for r in res), res

"""MAVSDK 4 (a client nobody here wrote) drives one simulated UAV through its API port."""

from __future__ import annotations

import asyncio
import math
import socket
import time

import numpy as np
import pytest

from gcs.domain import px4_modes as px4
from tests.contract.conftest import GROUND_UAV, RawGcs, scenario
from vehicles_sim.runner import SimRunner

mavsdk_asyncio = pytest.importorskip("mavsdk.asyncio")
pytestmark = pytest.mark.interop

OFFBOARD = px4.encode(px4.Px4Main.OFFBOARD)


def _free_udp_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


async def _fly(r: SimRunner, api_port: int) -> dict:
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.action import ActionAsync
    from mavsdk.asyncio.plugins.offboard import OffboardAsync, VelocityNedYaw
    from mavsdk.asyncio.plugins.telemetry import TelemetryAsync

    out: dict = {}
    config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    async with Mavsdk(config) as mav:
        await mav.add_any_connection(f"udpin://127.0.0.1:{api_port}")
        system = await mav.first_autopilot(timeout_s=10.0)
        assert system is not None
        telem, action, offboard = TelemetryAsync(system), ActionAsync(system), OffboardAsync(system)
        deadline = time.monotonic() + 10
        health = await telem.health()
        while not health.is_armable and time.monotonic() < deadline:
            await asyncio.sleep(0.2)
            health = await telem.health()
        out["health"] = health
        out["position"] = await telem.position()
        await action.set_takeoff_altitude(100.0)
        await action.arm()
        await action.takeoff()
        deadline = time.monotonic() + 20
        pos = await telem.position()
        while pos.relative_altitude_m < 90.0 and time.monotonic() < deadline:
            await asyncio.sleep(0.2)
            pos = await telem.position()
        out["climbed_to_m"] = pos.relative_altitude_m
        start = r.truth()["uav"]["pos_ned_m"][0].copy()
        await offboard.set_velocity_ned(VelocityNedYaw(0.0, 130.0, 0.0, 90.0))
        await offboard.start()
        await asyncio.sleep(15.0)
        out["mode"] = int(r.fleet("uav").mode[0])
        out["state"] = r.truth()["uav"]["state"][0].copy()
        out["moved_ne_m"] = r.truth()["uav"]["pos_ned_m"][0, :2] - start[:2]
        out["flight_mode"] = await telem.flight_mode()
        await offboard.stop()
    return out


def test_mavsdk_connects_reads_arms_takes_off_and_flies_offboard() -> None:
    gcs = RawGcs()
    api = _free_udp_port()
    try:
        with SimRunner(scenario(uav=GROUND_UAV), gcs=gcs.addr, api_base_port=api) as r:
            out = asyncio.run(_fly(r, api))
    finally:
        gcs.close()
    h = out["health"]
    assert h.is_armable and h.is_global_position_ok and h.is_home_position_ok
    assert abs(out["position"].latitude_deg - 47.397742) < 1e-4
    assert out["climbed_to_m"] >= 90.0
    from mavsdk.plugins.telemetry import FlightMode

    assert out["mode"] == OFFBOARD and out["flight_mode"] == FlightMode.OFFBOARD
    v, _, chi = out["state"][:3]
    assert abs(v - 130.0) < 2.0 and abs(math.degrees(chi) - 90.0) < 3.0
    assert out["moved_ne_m"][1] > 1200.0  # flew east (turning onto the heading first)
    assert np.isfinite(out["moved_ne_m"]).all()

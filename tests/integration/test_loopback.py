"""Loopback: the paper's fleet in its own process, the control center in this one, real UDP.

The link's proof: discovery within 3 s of simulated time, telemetry at the requested rates,
arming, velocity setpoints producing the motion the dynamics allow, and lost/found when the
fleet process dies and comes back.
"""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import LinkState, VehicleKind
from gcs.engines.fleet_process import FleetProcess
from gcs.link.dialect import swarmgcs as mav
from gcs.services.control_center import ControlCenter

pytestmark = pytest.mark.anyio

VELOCITY_MASK = 3527


def _velocity(vid: VehicleId, vel: tuple[float, float, float]):
    def factory() -> mav.MAVLink_message:
        return mav.MAVLink_set_position_target_local_ned_message(
            0, vid.sysid, 1, mav.MAV_FRAME_LOCAL_NED, VELOCITY_MASK, 0, 0, 0, *vel, 0, 0, 0, 0, 0
        )

    return factory


async def _until(pred, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(0.02)


class _Samples:
    """LOCAL_POSITION_NED of chosen vehicles, in vehicle time."""

    def __init__(self, cc: ControlCenter) -> None:
        self.by_vid: dict[VehicleId, list[tuple[float, tuple[float, ...]]]] = {}
        self.first_seen: dict[VehicleId, float] = {}
        cc.ingest.tap("LOCAL_POSITION_NED", self._on)
        cc.ingest.tap("HEARTBEAT", self._on_hb)

    def _on(self, vid: VehicleId, m: object) -> None:
        t = m.time_boot_ms / 1000.0  # type: ignore[attr-defined]
        self.by_vid.setdefault(vid, []).append(
            (t, (m.x, m.y, m.z, m.vx, m.vy, m.vz))  # type: ignore[attr-defined]
        )
        self.first_seen.setdefault(vid, t)

    def _on_hb(self, vid: VehicleId, m: object) -> None:
        pass

    def rate_hz(self, vid: VehicleId, t_from: float) -> float:
        ts = [t for t, _ in self.by_vid.get(vid, []) if t >= t_from]
        return (len(ts) - 1) / (ts[-1] - ts[0]) if len(ts) > 2 else 0.0

    def array(self, vid: VehicleId, t_from: float = -1.0) -> np.ndarray:
        rows = [(t, *v) for t, v in self.by_vid.get(vid, []) if t >= t_from]
        return np.array(sorted(rows), dtype=float)


async def test_paper_fleet_over_udp() -> None:
    ts = 10.0
    scenario = load_scenario("heterogeneous", [f"time_scale={ts}"])
    async with ControlCenter(scenario, listen=("127.0.0.1", 0)) as cc:
        samples = _Samples(cc)
        port = cc.addresses[0][1]
        with FleetProcess("heterogeneous", ("127.0.0.1", port), overrides=[f"time_scale={ts}"]):
            await _until(lambda: len(cc.store.records) == 16, 30.0, "16 vehicles")
            await _until(lambda: len(samples.first_seen) == 16, 10.0, "positions from all 16")
            # discovered within 3 s of each vehicle's simulated boot
            assert max(samples.first_seen.values()) <= 3.0
            kinds = [s.kind for s in cc.store.snapshot().values()]
            assert kinds.count(VehicleKind.UAV) == 6 and kinds.count(VehicleKind.UGV) == 10

            await cc.wait_configured()
            ugv, uav = VehicleId(0, 101), VehicleId(0, 1)
            # requested rates: the control center asked for telemetry_hz (10); one rover at 4 Hz
            await cc.commander.set_message_interval(
                [ugv], mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 4.0
            )
            t_req = cc.store.state(ugv).time_boot_s
            await asyncio.sleep(4.0 / ts)
            assert samples.rate_hz(ugv, t_req + 0.5) == pytest.approx(4.0, rel=0.15)
            assert samples.rate_hz(VehicleId(0, 102), t_req) == pytest.approx(10.0, rel=0.15)
            await cc.commander.set_message_interval(
                [ugv], mav.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 50.0
            )

            everyone = list(cc.store.snapshot())
            armed = await cc.commander.arm(everyone)
            assert all(r.ok for r in armed), armed
            await _until(lambda: all(s.armed for s in cc.store.snapshot().values()), 5.0, "armed")

            # rover: from its state, a 30 m/s north velocity setpoint; it accelerates at the limit
            cc.setpoints.set(ugv, _velocity(ugv, (30.0, 0.0, 0.0)))
            cc.setpoints.set(uav, _velocity(uav, (-150.0, 0.0, 0.0)))
            res = await cc.commander.set_mode([ugv, uav], "OFFBOARD")
            assert all(r.ok for r in res), res
            t0 = cc.store.state(ugv).time_boot_s
            await asyncio.sleep(12.0 / ts)
            cc.setpoints.clear()
            await cc.commander.hold([ugv, uav])

            a = samples.array(ugv, t0)
            t, vel = a[:, 0], a[:, 4:6]
            acc = np.linalg.norm(np.diff(vel, axis=0), axis=1) / np.diff(t)
            limit = scenario.ugv.accel_max_m_s2
            assert acc.max() <= limit * 1.05  # never beyond the limit
            assert np.median(acc[acc > 0.5]) == pytest.approx(limit, rel=0.1)  # and at it
            assert np.linalg.norm(vel[-1]) == pytest.approx(30.0, abs=0.5)

            # UAV: asked to fly the opposite way, it turns no tighter than its limits allow
            u = samples.array(uav, t0)
            tt, v = u[:, 0], u[:, 4:6]
            speed = np.linalg.norm(v, axis=1)
            heading = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
            rate = np.abs(np.diff(heading) / np.diff(tt))
            turning = rate > 0.02
            assert turning.sum() > 5
            radius = speed[1:][turning] / rate[turning]
            af = scenario.uav.airframe
            g = 9.8
            r_min = np.maximum.reduce(
                [
                    speed[1:][turning] ** 2 / (g * math.tan(math.radians(af.bank_max_deg))),
                    speed[1:][turning] ** 2 / (g * math.sqrt(af.load_factor_max**2 - 1)),
                    speed[1:][turning] / af.chi_rate_max_rad_s,
                ]
            )
            assert np.all(radius >= 0.95 * r_min)
            assert speed.min() >= af.v_min_m_s - 1.0


async def test_fleet_lost_within_4s_and_found_again() -> None:
    scenario = load_scenario("heterogeneous", ["time_scale=1"])
    async with ControlCenter(scenario, listen=("127.0.0.1", 0)) as cc:
        port = cc.addresses[0][1]
        fleet = FleetProcess(
            "heterogeneous", ("127.0.0.1", port), overrides=["time_scale=1"]
        ).start()
        try:
            await _until(lambda: len(cc.store.records) == 16, 30.0, "16 vehicles")
            await asyncio.sleep(1.5)
            fleet.kill()
            killed = time.monotonic()
            await _until(
                lambda: all(s.link_state == LinkState.LOST for s in cc.store.snapshot().values()),
                6.0,
                "all lost",
            )
            assert time.monotonic() - killed <= 4.0
            fleet = FleetProcess(
                "heterogeneous", ("127.0.0.1", port), overrides=["time_scale=1"]
            ).start()
            await _until(
                lambda: all(
                    s.link_state == LinkState.CONNECTED for s in cc.store.snapshot().values()
                ),
                30.0,
                "all found",
            )
            events = [e.kind for e in cc.store.events]
            assert events.count("lost") >= 16 and events.count("found") >= 16
            # the restarted fleet's clocks began again: the control center noticed the reboots
            assert events.count("rebooted") >= 16
        finally:
            fleet.stop()

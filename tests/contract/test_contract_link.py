"""Link behaviour: netem delay and loss, MAVLink 2 signing, GCS-link failsafe, multi-link fleets."""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path

import pytest

from gcs.domain import px4_modes as px4
from gcs.link.codec import load_or_create_key
from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import FLYING_UAV, ROVER, RawGcs, scenario
from vehicles_sim.runner import SimRunner

HOLD = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.LOITER)
RTL = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.RTL)
FOLLOW = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.FOLLOW_TARGET)


def test_netem_fixed_delay_both_directions(gcs: RawGcs, sim) -> None:
    net = {"tau_ca": {"delay_s": 0.5}, "tau_ac": {"delay_s": 0.5}}
    r = sim(scenario(uav=FLYING_UAV, network=net), time_scale=5)
    v = r.vehicles[0]
    gcs.wait_for(lambda m: True, "HEARTBEAT", v.sysid, timeout_s=3)
    ages = []
    for _ in range(20):
        since = time.monotonic()
        m = gcs.wait_for(lambda m: True, "GLOBAL_POSITION_INT", v.sysid, since)
        ages.append(r.truth()["t_s"] - m.time_boot_ms / 1000.0)
    assert min(ages) >= 0.45 and max(ages) <= 0.62  # 0.5 s downlink + <= one physics step
    rtts = []
    for _ in range(5):
        t0 = r.truth()["t_s"]
        assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (148,)) == 0
        rtts.append(r.truth()["t_s"] - t0)
    assert all(0.95 <= x <= 1.3 for x in rtts), rtts  # 0.5 up + 0.5 down in simulated time


def test_netem_random_delay_and_loss_are_measured(gcs: RawGcs, sim) -> None:
    net = {"tau_ac": {"delay_s": 0.4, "delay_mode": "random", "loss": 0.3}}
    r = sim(scenario(uav=FLYING_UAV, network=net, seed=7), time_scale=10)
    v = r.vehicles[0]
    gcs.wait_for(lambda m: True, "HEARTBEAT", v.sysid, timeout_s=3)
    t0 = r.truth()["t_s"] + 0.5
    time.sleep(4.0)
    t1 = r.truth()["t_s"] - 1.0  # everything stamped before t1 has been released by now
    stamps = sorted(m.time_boot_ms / 1000.0 for m in gcs.received("GLOBAL_POSITION_INT", v.sysid))
    window = [s for s in stamps if t0 <= s < t1]
    expected = (t1 - t0) * 10.0  # telemetry_hz, by the vehicle's own clock
    assert 0.6 < len(window) / expected < 0.8  # 30 % of the datagrams lost
    ep = r.endpoint(0)
    frac = ep.netem_down.dropped / (ep.netem_down.dropped + ep.netem_down.passed)
    assert 0.25 < frac < 0.35
    # random delays reorder datagrams: arrival order differs from stamp order
    arrival = [m.time_boot_ms for m in gcs.received("GLOBAL_POSITION_INT", v.sysid)]
    assert arrival != sorted(arrival)


@pytest.fixture
def key_file(tmp_path: Path) -> Path:
    path = tmp_path / "signing.key"
    load_or_create_key(path)
    assert (path.stat().st_mode & 0o777) == 0o600
    return path


def test_signing_accepts_signed_and_rejects_unsigned_or_forged(key_file: Path, sim) -> None:
    key = load_or_create_key(key_file)
    signed_gcs = RawGcs(key=key)
    plain = RawGcs()
    forger = RawGcs(key=os.urandom(32))
    try:
        sc = scenario(ugv=ROVER, link={"signing": {"enabled": True, "key_file": str(key_file)}})
        r = sim(sc, time_scale=5, gcs_addr=signed_gcs.addr)
        v = r.vehicles[0]
        hb = signed_gcs.wait_for(lambda m: True, "HEARTBEAT", v.sysid)
        assert hb.get_signed()  # telemetry is signed and verifies with the shared key
        cmd = mavlink.MAV_CMD_REQUEST_MESSAGE
        assert signed_gcs.command(v.port, v.sysid, cmd, (148,)) == 0
        for bad in (plain, forger):
            with pytest.raises(AssertionError):
                bad.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,), 0.5)
        assert r.counters()["rx_rejected"] >= 2
        assert not r.fleet("ugv").armed[0]
        assert signed_gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    finally:
        for g in (signed_gcs, plain, forger):
            g.close()


def test_signing_allow_unsigned_admits_plain_clients(key_file: Path, gcs: RawGcs, sim) -> None:
    link = {"signing": {"enabled": True, "key_file": str(key_file), "allow_unsigned": True}}
    r = sim(scenario(ugv=ROVER, link=link), time_scale=5)
    v = r.vehicles[0]
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    assert r.counters()["rx_rejected"] == 0


@pytest.mark.parametrize(("action", "failsafe_mode"), [("loiter", HOLD), ("rtl", RTL)])
def test_gcs_link_failsafe_and_resume(gcs: RawGcs, sim, action: str, failsafe_mode: int) -> None:
    link = {"gcs_failsafe_timeout_s": 2.0, "uav_failsafe_action": action}
    r = sim(scenario(uav=FLYING_UAV, ugv=ROVER, link=link), time_scale=10)
    uav, rover = r.vehicles
    gcs.heartbeat_to([uav.port, rover.port], period_s=0.02)  # 5 Hz simulated
    assert gcs.command(uav.port, uav.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 8)) == 0
    assert gcs.command(rover.port, rover.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    assert gcs.command(rover.port, rover.sysid, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH) == 0
    time.sleep(0.5)  # 5 simulated seconds with heartbeats: no failsafe
    assert r.fleet("uav").mode[0] == FOLLOW and not r.fleet("uav").in_failsafe[0]
    since = time.monotonic()
    gcs.heartbeat_to([])
    hb = gcs.wait_for(lambda m: m.custom_mode == failsafe_mode, "HEARTBEAT", uav.sysid, since, 2)
    assert hb.system_status == mavlink.MAV_STATE_CRITICAL
    gcs.wait_for(lambda m: m.custom_mode == HOLD, "HEARTBEAT", rover.sysid, since, 2)
    t_trip = r.truth()["t_s"]
    gcs.wait_for(lambda m: "GCS link lost" in m.text, "STATUSTEXT", uav.sysid, since)
    since = time.monotonic()
    gcs.heartbeat_to([uav.port, rover.port], period_s=0.02)
    gcs.wait_for(lambda m: m.custom_mode == FOLLOW, "HEARTBEAT", uav.sysid, since, 2)
    gcs.wait_for(lambda m: m.custom_mode == RTL, "HEARTBEAT", rover.sysid, since, 2)
    assert r.fleet("uav").failsafe_count[0] == 1
    assert t_trip > 2.0


def _consecutive_ports() -> tuple[RawGcs, RawGcs]:
    for _ in range(50):
        a = RawGcs()
        try:
            return a, RawGcs(port=a.addr[1] + 1)
        except OSError:
            a.close()
    raise RuntimeError("no two consecutive free UDP ports")


def test_fleet_beyond_250_spans_two_links() -> None:
    link0, link1 = _consecutive_ports()
    try:
        sc = scenario(ugv={"count": 260, "sysid_base": 1, "spawn": {"kind": "grid"}})
        with SimRunner(sc, gcs=link0.addr, time_scale=1.0) as r:
            assert [v.link for v in r.vehicles].count(1) == 10
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                ids0 = {m.get_srcSystem() for m in link0.received("HEARTBEAT")}
                ids1 = {m.get_srcSystem() for m in link1.received("HEARTBEAT")}
                if len(ids0) == 250 and len(ids1) == 10:
                    break
                time.sleep(0.1)
            assert ids0 == set(range(1, 251)) and ids1 == set(range(1, 11))
    finally:
        link0.close()
        link1.close()


def test_replies_go_back_to_the_requesting_address(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER))
    v = r.vehicles[0]
    other = RawGcs()
    try:
        since = time.monotonic()
        assert other.command(v.port, v.sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (148,)) == 0
        time.sleep(0.2)
        assert gcs.received("AUTOPILOT_VERSION", v.sysid, since) == []
        assert other.received("HEARTBEAT", v.sysid)  # a peer heard from also gets telemetry
    finally:
        other.close()


def test_api_port_gets_clean_telemetry(sim) -> None:
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    probe.settimeout(3.0)
    base = probe.getsockname()[1]
    gcs = RawGcs()
    try:
        net = {"tau_gc": {"loss": 1.0}}
        r = SimRunner(scenario(ugv=ROVER, network=net), gcs=gcs.addr, api_base_port=base)
        with r:
            data, _ = probe.recvfrom(65535)
            assert data[0] == 0xFD
            time.sleep(0.3)
            assert gcs.received() == []  # the GCS link loses everything, the API port nothing
    finally:
        probe.close()
        gcs.close()

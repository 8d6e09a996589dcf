"""Parameter protocol (real tunables, effective) and mission protocol (upload, download, fly)."""

from __future__ import annotations

import time

import numpy as np

from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import ROVER, RawGcs, scenario

ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)


def test_param_list_read_and_set_are_effective(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER), time_scale=5)
    v = r.vehicles[0]
    since = time.monotonic()
    gcs.send(mavlink.MAVLink_param_request_list_message(v.sysid, 1), v.port)
    first = gcs.wait_for(lambda m: True, "PARAM_VALUE", v.sysid, since)
    n = first.param_count
    deadline = time.monotonic() + 3
    while len(gcs.received("PARAM_VALUE", v.sysid, since)) < n and time.monotonic() < deadline:
        time.sleep(0.02)
    values = {m.param_id: m.param_value for m in gcs.received("PARAM_VALUE", v.sysid, since)}
    assert len(values) == n
    assert values["GND_SPEED_MAX"] == 40.0 and values["GND_ACCEL_MAX"] == 10.0
    assert values["SYSID_THISMAV"] == 101.0
    assert sorted(m.param_index for m in gcs.received("PARAM_VALUE", v.sysid, since)) == list(
        range(n)
    )

    since = time.monotonic()
    gcs.send(mavlink.MAVLink_param_set_message(v.sysid, 1, b"GND_SPEED_MAX", 3.0, 9), v.port)
    echo = gcs.wait_for(lambda m: m.param_id == "GND_SPEED_MAX", "PARAM_VALUE", v.sysid, since)
    assert echo.param_value == 3.0
    since = time.monotonic()
    gcs.send(mavlink.MAVLink_param_set_message(v.sysid, 1, b"GND_SPEED_MAX", -5.0, 9), v.port)
    echo = gcs.wait_for(lambda m: m.param_id == "GND_SPEED_MAX", "PARAM_VALUE", v.sysid, since)
    assert echo.param_value == 3.0  # rejected: the old value comes back, with a reason
    gcs.wait_for(lambda m: "GND_SPEED_MAX" in m.text, "STATUSTEXT", v.sysid, since)
    since = time.monotonic()
    gcs.send(mavlink.MAVLink_param_request_read_message(v.sysid, 1, b"NAV_ACC_RAD", -1), v.port)
    assert gcs.wait_for(lambda m: True, "PARAM_VALUE", v.sysid, since).param_id == "NAV_ACC_RAD"

    # effective: the rover now cannot exceed 3 m/s
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    for _ in range(20):
        gcs.send(
            mavlink.MAVLink_set_position_target_local_ned_message(
                0, v.sysid, 1, 1, 3527, 0, 0, 0, 20.0, 0, 0, 0, 0, 0, 0, 0
            ),
            v.port,
        )
        time.sleep(0.05)
    assert abs(np.linalg.norm(r.truth()["ugv"]["vel_ned_m_s"][0]) - 3.0) < 1e-9


def _item(
    seq: int, ne: tuple[float, float], cmd: int = mavlink.MAV_CMD_NAV_WAYPOINT, p1: float = 0
):
    lat, lon, _ = ORIGIN.ned_to_geodetic(ne[0], ne[1], 0.0)
    return mavlink.MAVLink_mission_item_int_message(
        101, 1, seq, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, cmd, 0, 1,
        p1, 0, 0, float("nan"), round(lat * 1e7), round(lon * 1e7), 0.0, 0,
    )  # fmt: skip


def upload(gcs: RawGcs, port: int, sysid: int, items: list, drop_first: bool = False) -> int:
    """Run the upload protocol as a GCS; returns the MISSION_ACK type."""
    since = time.monotonic()
    gcs.send(mavlink.MAVLink_mission_count_message(sysid, 1, len(items), 0), port)
    answered: set[int] = set()
    dropped = not drop_first
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline:
        acks = gcs.received("MISSION_ACK", sysid, since)
        if acks:
            return int(acks[-1].type)
        for req in gcs.received("MISSION_REQUEST_INT", sysid, since):
            key = id(req)
            if key in answered:
                continue
            answered.add(key)
            if not dropped:
                dropped = True  # ignore the first request: the vehicle must re-request
                continue
            gcs.send(items[req.seq], port)
        time.sleep(0.01)
    raise AssertionError("no MISSION_ACK")


def test_mission_upload_download_fly_and_clear(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv={**ROVER, "speed_max_m_s": 20.0}), time_scale=10)
    v = r.vehicles[0]
    gcs.wait_for(lambda m: True, "HEARTBEAT", v.sysid)
    wps = [(50.0, 0.0), (50.0, 60.0), (0.0, 60.0)]
    items = [_item(k, ne) for k, ne in enumerate(wps)]
    assert upload(gcs, v.port, v.sysid, items) == mavlink.MAV_MISSION_ACCEPTED

    since = time.monotonic()
    gcs.send(mavlink.MAVLink_mission_request_list_message(v.sysid, 1, 0), v.port)
    count = gcs.wait_for(lambda m: True, "MISSION_COUNT", v.sysid, since)
    assert count.count == 3
    for k in range(3):
        since = time.monotonic()
        gcs.send(mavlink.MAVLink_mission_request_int_message(v.sysid, 1, k, 0), v.port)
        got = gcs.wait_for(lambda m, k=k: m.seq == k, "MISSION_ITEM_INT", v.sysid, since)
        assert (got.x, got.y, got.command) == (items[k].x, items[k].y, items[k].command)

    since = time.monotonic()
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 4)) == 0
    for k in range(3):
        gcs.wait_for(lambda m, k=k: m.seq == k, "MISSION_ITEM_REACHED", v.sysid, since, 10)
    pos = r.truth()["ugv"]["pos_ned_m"][0]
    assert np.hypot(pos[0] - 0.0, pos[1] - 60.0) < 2.5  # within the acceptance radius
    cur = gcs.wait_for(lambda m: m.mission_state == 5, "MISSION_CURRENT", v.sysid, since)
    assert cur.total == 3
    time.sleep(0.3)
    assert np.linalg.norm(r.truth()["ugv"]["vel_ned_m_s"][0]) < 0.5  # stopped at the end

    since = time.monotonic()
    gcs.send(mavlink.MAVLink_mission_clear_all_message(v.sysid, 1, 0), v.port)
    assert gcs.wait_for(lambda m: True, "MISSION_ACK", v.sysid, since).type == 0
    gcs.send(mavlink.MAVLink_mission_request_list_message(v.sysid, 1, 0), v.port)
    assert gcs.wait_for(lambda m: True, "MISSION_COUNT", v.sysid, since).count == 0


def test_mission_upload_re_requests_after_timeout(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER), time_scale=2)
    v = r.vehicles[0]
    items = [_item(k, (10.0 * k, 0.0)) for k in range(2)]
    t0 = time.monotonic()
    assert upload(gcs, v.port, v.sysid, items, drop_first=True) == mavlink.MAV_MISSION_ACCEPTED
    reqs = [m for m in gcs.received("MISSION_REQUEST_INT", v.sysid, t0) if m.seq == 0]
    assert len(reqs) >= 2  # the first request was ignored and repeated after 1.5 s
    assert time.monotonic() - t0 >= 1.4
    assert len(r.fleet("ugv").missions[0]) == 2


def test_unsupported_mission_items_are_refused(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER))
    v = r.vehicles[0]
    bad = [_item(0, (0.0, 0.0), cmd=mavlink.MAV_CMD_DO_JUMP)]
    assert upload(gcs, v.port, v.sysid, bad) == mavlink.MAV_MISSION_UNSUPPORTED
    assert r.fleet("ugv").missions[0] == []

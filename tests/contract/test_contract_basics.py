"""Identity, telemetry rates, REQUEST_MESSAGE and COMMAND_ACK for every command."""

from __future__ import annotations

import math
import time

from gcs.domain import px4_modes as px4
from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import FLYING_UAV, ROVER, RawGcs, scenario

HOLD = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.LOITER)


def test_heartbeats_identify_px4_vehicles(gcs: RawGcs, sim) -> None:
    r = sim(scenario(uav=FLYING_UAV, ugv={**ROVER, "count": 2}))
    assert [v.sysid for v in r.vehicles] == [1, 101, 102]
    for sysid, mav_type, armed in ((1, mavlink.MAV_TYPE_FIXED_WING, True), (101, 2 * 5, False)):
        hb = gcs.wait_for(lambda m: True, "HEARTBEAT", sysid)
        assert hb.get_srcComponent() == 1
        assert hb.autopilot == mavlink.MAV_AUTOPILOT_PX4
        assert hb.type == mav_type
        assert hb.custom_mode == HOLD
        assert hb.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        assert bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED) == armed
    sys_status = gcs.wait_for(lambda m: True, "SYS_STATUS", 101)
    needed = (
        mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
        | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
        | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
        | mavlink.MAV_SYS_STATUS_SENSOR_GPS
        | mavlink.MAV_SYS_STATUS_PREARM_CHECK
    )
    assert sys_status.onboard_control_sensors_health & needed == needed
    assert 0 < sys_status.battery_remaining <= 100
    ext = gcs.wait_for(lambda m: True, "EXTENDED_SYS_STATE", 1)
    assert ext.landed_state == mavlink.MAV_LANDED_STATE_IN_AIR


def _rate_hz(gcs: RawGcs, mtype: str, sysid: int, window_s: float) -> float:
    """Messages per simulated second over a wall window, using the vehicle's own clock."""
    since = time.monotonic()
    time.sleep(window_s)
    msgs = gcs.received(mtype, sysid, since)
    stamps = [m.time_boot_ms for m in msgs]
    if len(stamps) < 2:
        return 0.0
    return (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / 1000.0)


def test_telemetry_rates_and_set_message_interval(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER, sim={"telemetry_hz": 10.0}))
    port = r.vehicles[0].port
    gcs.wait_for(lambda m: True, "ATTITUDE", 101)
    assert abs(_rate_hz(gcs, "GLOBAL_POSITION_INT", 101, 1.0) - 10.0) < 0.5
    assert abs(_rate_hz(gcs, "LOCAL_POSITION_NED", 101, 0.5) - 10.0) < 1.0
    att = mavlink.MAVLINK_MSG_ID_ATTITUDE
    assert gcs.command(port, 101, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (att, 500_000)) == 0
    assert abs(_rate_hz(gcs, "ATTITUDE", 101, 1.5) - 2.0) < 0.3
    assert gcs.command(port, 101, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (att, -1)) == 0
    time.sleep(0.2)
    since = time.monotonic()
    time.sleep(0.5)
    assert gcs.received("ATTITUDE", 101, since) == []
    assert gcs.command(port, 101, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (att, 0)) == 0
    assert abs(_rate_hz(gcs, "ATTITUDE", 101, 1.0) - 10.0) < 1.0
    hud = mavlink.MAVLINK_MSG_ID_VFR_HUD  # off by default, on request
    assert gcs.command(port, 101, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (hud, 200_000)) == 0
    assert abs(_rate_hz_any(gcs, "VFR_HUD", 101, 1.0) - 50.0) < 15.0  # wall rate at x10


def _rate_hz_any(gcs: RawGcs, mtype: str, sysid: int, window_s: float) -> float:
    since = time.monotonic()
    time.sleep(window_s)
    return len(gcs.received(mtype, sysid, since)) / window_s


def test_request_message_answers(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv={**ROVER, "count": 2}))
    uids = []
    for v in r.vehicles:
        since = time.monotonic()
        res = gcs.command(v.port, v.sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (148,))
        assert res == mavlink.MAV_RESULT_ACCEPTED
        ver = gcs.wait_for(lambda m: True, "AUTOPILOT_VERSION", v.sysid, since)
        caps = ver.capabilities
        for bit in (
            mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2,
            mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT,
            mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
            mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED,
            mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
        ):
            assert caps & bit
        uids.append(ver.uid)
        since = time.monotonic()
        assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (242,)) == 0
        home = gcs.wait_for(lambda m: True, "HOME_POSITION", v.sysid, since)
        assert abs(home.latitude * 1e-7 - 47.397742) < 1e-3
        res = gcs.command(v.port, v.sysid, mavlink.MAV_CMD_REQUEST_MESSAGE, (9999,))
        assert res == mavlink.MAV_RESULT_UNSUPPORTED
    assert len(set(uids)) == len(uids) and all(uids)


def test_every_command_gets_an_ack(gcs: RawGcs, sim) -> None:
    r = sim(scenario(uav=FLYING_UAV, ugv=ROVER))
    uav, rover = r.vehicles
    nan = math.nan
    cases = [
        (rover, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,), mavlink.MAV_RESULT_ACCEPTED),
        (rover, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (nan,), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (7,), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, nan, nan, nan, nan), 3),
        (rover, mavlink.MAV_CMD_NAV_LAND, (), mavlink.MAV_RESULT_UNSUPPORTED),
        (rover, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 3), mavlink.MAV_RESULT_ACCEPTED),
        (rover, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 8), mavlink.MAV_RESULT_UNSUPPORTED),
        (rover, mavlink.MAV_CMD_DO_SET_MODE, (1, 42, 0), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_DO_SET_MODE, (nan, 4, 3), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 4), mavlink.MAV_RESULT_DENIED),  # no mission
        (rover, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, (), mavlink.MAV_RESULT_ACCEPTED),
        (rover, mavlink.MAV_CMD_DO_CHANGE_SPEED, (1, 5.0, -1), mavlink.MAV_RESULT_ACCEPTED),
        (rover, mavlink.MAV_CMD_DO_CHANGE_SPEED, (1, nan, -1), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_DO_SET_HOME, (1,), mavlink.MAV_RESULT_ACCEPTED),
        (rover, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, (nan, 1e5), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_REQUEST_MESSAGE, (-4,), mavlink.MAV_RESULT_DENIED),
        (rover, mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, (1,), 0),
        (rover, 31337, (), mavlink.MAV_RESULT_UNSUPPORTED),
        (rover, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0,), mavlink.MAV_RESULT_ACCEPTED),
        (uav, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0,), mavlink.MAV_RESULT_DENIED),  # in air
        (uav, mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, nan, nan, nan, math.inf), 2),
        (uav, mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, nan, nan, nan, 488.0 + 600.0), 0),
        (uav, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 8), mavlink.MAV_RESULT_ACCEPTED),
        (uav, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0), mavlink.MAV_RESULT_ACCEPTED),
        (uav, mavlink.MAV_CMD_DO_SET_MODE, (1, 1, 0), mavlink.MAV_RESULT_UNSUPPORTED),
        (uav, mavlink.MAV_CMD_DO_REPOSITION, (-1, 1, 0, nan, 47.4, 8.55, 1088.0), 0),
        (uav, mavlink.MAV_CMD_NAV_LAND, (), mavlink.MAV_RESULT_ACCEPTED),
        (uav, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, (), mavlink.MAV_RESULT_ACCEPTED),
    ]
    for v, cmd, params, expected in cases:
        assert gcs.command(v.port, v.sysid, cmd, params) == expected, (v.kind, cmd, params)
    # COMMAND_INT is answered too (lat/lon as integers)
    since = time.monotonic()
    msg = mavlink.MAVLink_command_int_message(
        1, 1, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, mavlink.MAV_CMD_DO_REPOSITION,
        0, 0, -1, 1, 0, nan, 474000000, 85500000, 500.0,
    )  # fmt: skip
    gcs.send(msg, uav.port)
    ack = gcs.wait_for(
        lambda m: m.command == mavlink.MAV_CMD_DO_REPOSITION, "COMMAND_ACK", 1, since
    )
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    hb = gcs.wait_for(lambda m: m.custom_mode == HOLD, "HEARTBEAT", 1, since)
    assert hb.custom_mode == HOLD
    assert r.counters()["commands"] == len(cases) + 1

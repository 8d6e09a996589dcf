"""Arm / takeoff / offboard setpoints move the vehicles the way the dynamics say."""

from __future__ import annotations

import math
import time

import numpy as np

from gcs.domain import px4_modes as px4
from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import GROUND_UAV, ROVER, RawGcs, scenario

OFFBOARD = px4.encode(px4.Px4Main.OFFBOARD)
HOLD = px4.encode(px4.Px4Main.AUTO, px4.Px4AutoSub.LOITER)
VEL_MASK, POS_MASK = 3527, 3576


def _velocity(gcs: RawGcs, port: int, sysid: int, vn: float, ve: float, vd: float = 0.0) -> None:
    gcs.send(
        mavlink.MAVLink_set_position_target_local_ned_message(
            0, sysid, 1, mavlink.MAV_FRAME_LOCAL_NED, VEL_MASK, 0, 0, 0, vn, ve, vd, 0, 0, 0, 0, 0
        ),
        port,
    )


def test_rover_arms_goes_offboard_and_accelerates_at_its_limit(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv={**ROVER, "accel_max_m_s2": 2.0, "speed_max_m_s": 8.0}), time_scale=5)
    v = r.vehicles[0]
    assert gcs.set_param(v.port, v.sysid, "COM_OF_LOSS_T", 3.0) == 3.0  # robust to a busy host
    since = time.monotonic()
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    armed = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    gcs.wait_for(lambda m: m.base_mode & armed, "HEARTBEAT", v.sysid, since, timeout_s=1.0)
    with gcs.lock:
        t_ack = next(t for t, _, m in gcs.messages if t >= since and m.get_type() == "COMMAND_ACK")
        t_hb = next(
            t
            for t, _, m in gcs.messages
            if t >= since and m.get_type() == "HEARTBEAT" and m.base_mode & armed
        )
    assert t_hb - t_ack < 0.1  # sent right after arming, not at the next 1 Hz (0.2 s wall) beat
    _velocity(gcs, v.port, v.sysid, 6.0, 0.0)
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    t_start = r.truth()["t_s"]
    samples = []
    for _ in range(40):
        _velocity(gcs, v.port, v.sysid, 6.0, 0.0)
        time.sleep(0.05)
        tr = r.truth()
        samples.append((tr["t_s"], tr["ugv"]["vel_ned_m_s"][0, 0]))
    ramp = [(t, s) for t, s in samples if 0.2 < s < 5.8]
    assert len(ramp) >= 3
    slope = np.polyfit([t for t, _ in ramp], [s for _, s in ramp], 1)[0]
    assert abs(slope - 2.0) < 0.05  # dv/dt = accel_max
    assert abs(samples[-1][1] - 6.0) < 1e-6
    assert samples[-1][0] - t_start > 3.0
    assert r.fleet("ugv").mode[0] == OFFBOARD
    streamed = gcs.received("HEARTBEAT", v.sysid, since)
    assert streamed and streamed[-1].custom_mode == OFFBOARD
    _velocity(gcs, v.port, v.sysid, 6.0, 0.0)
    gpi = gcs.wait_for(lambda m: True, "GLOBAL_POSITION_INT", v.sysid, time.monotonic())
    assert gpi.vx == 600 and gpi.vy == 0  # cm/s on the wire


def test_offboard_setpoint_loss_falls_back_to_hold(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER), time_scale=5)
    v = r.vehicles[0]
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    _velocity(gcs, v.port, v.sysid, 3.0, 0.0)
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    since = time.monotonic()
    hb = gcs.wait_for(lambda m: m.custom_mode == HOLD, "HEARTBEAT", v.sysid, since, 3.0)
    assert hb.custom_mode == HOLD
    time.sleep(0.8)  # 4 simulated seconds: braked to a stop
    assert np.linalg.norm(r.truth()["ugv"]["vel_ned_m_s"][0]) < 1e-9
    assert r.fleet("ugv").offboard_lost[0] == 1
    text = gcs.wait_for(lambda m: "offboard" in m.text, "STATUSTEXT", v.sysid, since)
    assert text.severity == mavlink.MAV_SEVERITY_WARNING


def test_nan_and_out_of_range_setpoints_are_ignored_and_counted(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER))
    v = r.vehicles[0]
    gcs.wait_for(lambda m: True, "HEARTBEAT", v.sysid)
    _velocity(gcs, v.port, v.sysid, math.nan, 0.0)
    _velocity(gcs, v.port, v.sysid, 1e6, 0.0)
    gcs.send(
        mavlink.MAVLink_set_position_target_local_ned_message(
            0, v.sysid, 1, 42, VEL_MASK, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0
        ),
        v.port,
    )
    deadline = time.monotonic() + 2
    while r.counters()["setpoints_rejected"] < 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    assert r.counters()["setpoints_rejected"] == 3
    assert r.fleet("ugv").sp_kind[0] == 0  # nothing was taken
    gcs.wait_for(lambda m: "setpoint ignored" in m.text, "STATUSTEXT", v.sysid)


def test_uav_arms_on_ground_takes_off_and_flies_offboard_velocity(gcs: RawGcs, sim) -> None:
    r = sim(scenario(uav=GROUND_UAV), time_scale=10)
    v = r.vehicles[0]
    assert gcs.set_param(v.port, v.sysid, "COM_OF_LOSS_T", 3.0) == 3.0  # robust to a busy host
    ext = gcs.wait_for(lambda m: True, "EXTENDED_SYS_STATE", v.sysid)
    assert ext.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
    nan = math.nan
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_NAV_TAKEOFF, (0,) * 6 + (nan,)) == 1 + 1
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    assert (
        gcs.command(v.port, v.sysid, mavlink.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, nan, nan, nan, nan))
        == 0
    )
    gcs.wait_for(lambda m: m.relative_alt > 95_000, "GLOBAL_POSITION_INT", v.sysid, timeout_s=6)
    gcs.wait_for(lambda m: m.custom_mode == HOLD, "HEARTBEAT", v.sysid, timeout_s=3)
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    for _ in range(300):  # 6 wall s = 60 simulated s of "fly east at 150 m/s, climb 5 m/s"
        _velocity(gcs, v.port, v.sysid, 0.0, 150.0, -5.0)  # 5 Hz in simulated time
        time.sleep(0.02)
    state = r.truth()["uav"]["state"][0]
    assert abs(state[0] - 150.0) < 1.0  # airspeed
    assert abs(math.degrees(state[2]) - 90.0) < 1.0  # heading east
    assert abs(-150.0 * math.sin(state[1]) + 5.0) < 1.0  # climbing at 5 m/s
    assert r.fleet("uav").mode[0] == OFFBOARD


def test_uav_never_turns_tighter_than_its_limits(gcs: RawGcs, sim) -> None:
    uav = {**GROUND_UAV, "airframe": {"turn_radius_min_m": 1500.0}}
    uav["spawn"] = {
        "kind": "explicit",
        "states": [{"pos_ned_m": [0.0, 0.0, -500.0], "speed_m_s": 150.0, "heading_deg": 0.0}],
    }
    r = sim(scenario(uav=uav), time_scale=10)
    v = r.vehicles[0]
    assert gcs.set_param(v.port, v.sysid, "COM_OF_LOSS_T", 3.0) == 3.0  # robust to a busy host
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    track = []
    for _ in range(225):  # command a U-turn: a tight turn is wanted, the airframe refuses
        _velocity(gcs, v.port, v.sysid, -150.0, 1.0)  # 5 Hz in simulated time
        time.sleep(0.02)
        track.append(r.truth()["uav"]["state"][0, 3:5].copy())
    assert r.fleet("uav").mode[0] == OFFBOARD
    track = np.array(track)
    east_span = track[:, 1].max() - track[:, 1].min()
    assert east_span > 2 * 1500.0 * 0.99  # the half circle has at least R_min
    assert abs(abs(math.degrees(r.truth()["uav"]["state"][0, 2])) - 180.0) < 5.0

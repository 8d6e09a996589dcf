"""The UGV control-input buffer (6.2.5.2) and the UAV centre buffer (6.2.5.3) over MAVLink."""

from __future__ import annotations

import math
import time

import numpy as np

from gcs.domain import px4_modes as px4
from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from tests.contract.conftest import FLYING_UAV, ROVER, RawGcs, scenario

OFFBOARD = px4.encode(px4.Px4Main.OFFBOARD)
ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)


def _plan(sysid: int, plan_id: int, t0_s: float, acc_n: list[float], dt_s: float = 1.0):
    k = len(acc_n)
    return mavlink.MAVLink_swarm_accel_sequence_message(
        sysid, 1, int(t0_s * 1e6), plan_id, int(dt_s * 1000), k,
        acc_n + [0.0] * (8 - k), [0.0] * 8,
    )  # fmt: skip


def _snap(r) -> tuple[float, float, float]:
    """(t, north velocity, north acceleration) of rover 0, one consistent snapshot."""
    with r.lock:
        f = r.fleet("ugv")
        return r.t_s, float(f.vel_ne_m_s[0, 0]), float(f.acc_ne_m_s2[0, 0])


def _at(r, t_s: float) -> tuple[float, float, float]:
    """The first snapshot at or after simulated time t_s."""
    while True:
        s = _snap(r)
        if s[0] >= t_s:
            return s
        time.sleep(0.002)


def test_accel_sequences_late_lost_and_out_of_order(gcs: RawGcs, sim) -> None:
    r = sim(scenario(ugv=ROVER, flocking={"n_tau": 3}), time_scale=5)
    v = r.vehicles[0]
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,)) == 0
    t = r.truth()["t_s"] + 0.5
    gcs.send(_plan(v.sysid, 1, t, [1.0, 1.0, 1.0]), v.port)
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    # plan 1 is all the rover gets: it runs elements 1 and 2 (delayed), then starves and stops
    ts, vel, acc = _at(r, t + 1.2)
    if ts < t + 2.98:
        assert abs(vel - (ts - t)) < 0.03 and abs(acc - 1.0) < 1e-6  # v = 1 m/s^2 (t - t0)
    ts, vel, _ = _at(r, t + 3.5)
    assert vel == 0.0  # braked at 10 m/s^2 from 3 m/s within 0.3 s
    buf = r.fleet("ugv").buffer
    assert 95 <= buf.delayed_steps[0] <= 105  # elements 1..2 from the old plan: 2 s at 50 Hz
    assert buf.starved_steps[0] > 0
    status = gcs.wait_for(lambda m: m.starved_steps > 0, "SWARM_SEQUENCE_STATUS", v.sysid)
    assert status.plan_id == 0 and status.buffered == 1
    assert r.fleet("ugv").mode[0] == OFFBOARD  # buffer-driven rovers do not fail over

    # newest plan wins; an older plan arriving late is held but not executed
    t2 = r.truth()["t_s"] + 0.3
    gcs.send(_plan(v.sysid, 3, t2, [0.5, 0.5, 0.5]), v.port)
    gcs.send(_plan(v.sysid, 2, t2 - 0.5, [-2.0, -2.0, -2.0]), v.port)
    _, _, acc = _at(r, t2 + 0.1)
    assert abs(acc - 0.5) < 1e-6  # not -2
    assert r.fleet("ugv").last_lookup.plan_id[0] == 3

    # a plan that starts in the future: the rover keeps executing the older one until then
    t3 = r.truth()["t_s"] + 1.0
    gcs.send(_plan(v.sysid, 4, t3, [-0.5, -0.5]), v.port)
    ts, _, acc = _at(r, t3 - 0.6)
    if ts < t3:
        assert abs(acc - 0.5) < 1e-6
    _, _, acc = _at(r, t3 + 0.3)
    assert abs(acc + 0.5) < 1e-6
    seq = gcs.wait_for(lambda m: m.plan_id == 4, "SWARM_SEQUENCE_STATUS", v.sysid)
    assert seq.element in (0, 1)


def _centre(sysid: int, t_ms: int, ne: tuple[float, float], vel_ne: tuple[float, float]):
    lat, lon, alt = ORIGIN.ned_to_geodetic(ne[0], ne[1], 0.0)
    return mavlink.MAVLink_follow_target_message(
        t_ms, 3, round(lat * 1e7), round(lon * 1e7), alt, [vel_ne[0], vel_ne[1], 0.0],
        [0.0] * 3, [1.0, 0, 0, 0], [0.0] * 3, [0.0] * 3, 0,
    )  # fmt: skip


def _feed_centre(gcs, r, v, duration_s: float, start_ne, vel_ne, setpoint=None) -> list[float]:
    """Send the centre at ~5 Hz simulated; returns UAV-centre horizontal distances."""
    dists = []
    t_end = r.truth()["t_s"] + duration_s
    t0 = r.truth()["t_s"]
    while True:
        tr = r.truth()
        t = tr["t_s"]
        if t >= t_end:
            return dists
        c = np.array(start_ne) + np.array(vel_ne) * (t - t0)
        gcs.send(_centre(v.sysid, int(t * 1000), tuple(c), vel_ne), v.port)
        if setpoint is not None:
            setpoint()
        p = tr["uav"]["pos_ned_m"][0]
        dists.append(math.hypot(p[0] - c[0], p[1] - c[1]))
        time.sleep(0.01)


def test_follow_target_goes_to_then_circles_the_moving_centre(gcs: RawGcs, sim) -> None:
    r = sim(scenario(uav=FLYING_UAV, flocking={}), time_scale=15)
    v = r.vehicles[0]
    r_circle = 100.0 / (math.pi / 12)
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 4, 8)) == 0
    approach = _feed_centre(gcs, r, v, 60.0, (3000.0, 0.0), (0.0, 20.0))
    assert approach[0] > 3 * r_circle and approach[-1] < 2 * r_circle
    settled = _feed_centre(gcs, r, v, 90.0, (3000.0, 1200.0), (0.0, 20.0))
    d = np.array(settled[len(settled) // 3 :])
    inside = np.mean((d >= 0.9 * r_circle) & (d <= 1.5 * r_circle))
    assert inside >= 0.95, (inside, d.min(), d.max())
    assert r.truth()["uav"]["state"][0, 0] >= 100.0  # never below v_min


def test_offboard_without_setpoints_follows_a_fresh_centre(gcs: RawGcs, sim) -> None:
    r = sim(scenario(uav=FLYING_UAV, flocking={}), time_scale=10)
    v = r.vehicles[0]
    assert gcs.set_param(v.port, v.sysid, "COM_OF_LOSS_T", 1.5) == 1.5  # robust to a busy host

    def vel() -> None:
        gcs.send(
            mavlink.MAVLink_set_position_target_local_ned_message(
                0, v.sysid, 1, 1, 3527, 0, 0, 0, 120.0, 0, 0, 0, 0, 0, 0, 0
            ),
            v.port,
        )

    vel()
    assert gcs.command(v.port, v.sysid, mavlink.MAV_CMD_DO_SET_MODE, (1, 6, 0)) == 0
    _feed_centre(gcs, r, v, 5.0, (800.0, 0.0), (0.0, 0.0), setpoint=vel)
    fleet = r.fleet("uav")
    assert not fleet.fallback_follow[0]
    d = _feed_centre(gcs, r, v, 90.0, (800.0, 0.0), (0.0, 0.0))  # setpoints stop
    assert fleet.mode[0] == OFFBOARD and fleet.fallback_follow[0]
    r_circle = 100.0 / (math.pi / 12)
    tail = np.array(d[len(d) // 2 :])
    assert np.mean((tail >= 0.9 * r_circle) & (tail <= 1.5 * r_circle)) >= 0.95
    assert fleet.offboard_lost[0] == 0

"""Pure pieces of the vehicle side: input/centre buffers, netem, sysid assignment, spawn, params."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.network import LinkImpairment
from gcs.config.vehicles import ExplicitSpawn, GridSpawn, RandomSpawn
from vehicles_sim.assignment import assign_vehicles
from vehicles_sim.autopilot.accel_buffer import AccelSequenceBuffer
from vehicles_sim.autopilot.centre_buffer import CentreBuffer
from vehicles_sim.netem import DelayQueue, Netem
from vehicles_sim.spawn import initial_states


def test_buffer_prefers_newest_covering_plan_and_falls_back() -> None:
    buf = AccelSequenceBuffer(2, n_tau=3)
    buf.insert(0, 1, 0.0, 1.0, np.array([[1, 0], [2, 0], [3, 0]]))
    buf.insert(0, 2, 1.0, 1.0, np.array([[10, 0], [20, 0], [30, 0]]))
    look = buf.lookup(0.5)
    assert look.acc_ne_m_s2[0, 0] == 1 and look.plan_id[0] == 1 and look.delayed[0]
    assert not look.covered[1] and not look.starved[1]  # rover 1 holds nothing
    look = buf.lookup(1.5)
    assert look.acc_ne_m_s2[0, 0] == 10 and look.element[0] == 0 and not look.delayed[0]
    look = buf.lookup(2.5)
    assert look.acc_ne_m_s2[0, 0] == 20 and look.delayed[0]  # plan 3 late: element 1 of plan 2
    look = buf.lookup(4.0)
    assert not look.covered[0] and look.starved[0]
    buf.insert(0, 5, 10.0, 0.5, np.array([[7, 7]]))  # future plan while older ones expired
    assert buf.lookup(10.2).acc_ne_m_s2[0].tolist() == [7.0, 7.0]


def test_buffer_keeps_n_tau_newest_and_counts_steps() -> None:
    buf = AccelSequenceBuffer(1, n_tau=2)
    for pid in (1, 2, 3):
        assert buf.insert(0, pid, float(pid), 1.0, np.ones((3, 2)))
    assert sorted(buf.plan_id[0].tolist()) == [2, 3]
    assert not buf.insert(0, 1, 1.0, 1.0, np.ones((3, 2)))  # older than all held: dropped
    assert not buf.insert(0, 3, 3.0, 1.0, np.ones((3, 2)))  # duplicate
    assert buf.dropped[0] == 2
    driven = np.array([True])
    for t in np.arange(3.0, 6.0, 0.02):
        buf.lookup(float(t), driven)
    assert buf.delayed_steps[0] == 100 and buf.starved_steps[0] == 0
    # a control-center restart (low plan id after the newest expired) clears the buffer
    assert buf.insert(0, 1, 100.0, 1.0, np.ones((1, 2)))
    assert buf.plan_id[0].tolist().count(-1) == 1
    with pytest.raises(ValueError):
        buf.insert(0, 9, 0.0, 0.0, np.ones((1, 2)))


def test_centre_buffer_uses_newest_stamp_and_predicts() -> None:
    c = CentreBuffer(1)
    assert c.offer(0, 10.0, np.array([0.0, 0.0, 0.0]), np.array([1.0, 2.0, 0.0]))
    assert not c.offer(0, 9.0, np.array([50.0, 0.0, 0.0]), np.zeros(3))  # arrived late
    pos, _ = c.predict(12.0, np.array([5.0]))
    np.testing.assert_allclose(pos[0], [2.0, 4.0, 0.0])
    pos, _ = c.predict(100.0, np.array([5.0]))
    np.testing.assert_allclose(pos[0], [5.0, 10.0, 0.0])  # horizon capped at the timeout
    assert c.fresh(14.0, np.array([5.0]))[0] and not c.fresh(16.0, np.array([5.0]))[0]


def test_netem_loss_rate_and_delay_distribution_are_seeded() -> None:
    a = Netem(LinkImpairment(delay_s=2.0, delay_mode="random", loss=0.25), "1:0:cg")
    b = Netem(LinkImpairment(delay_s=2.0, delay_mode="random", loss=0.25), "1:0:cg")
    da = [a.decide() for _ in range(20000)]
    assert da == [b.decide() for _ in range(20000)]
    kept = np.array([d for d in da if d is not None])
    assert abs(1 - kept.size / 20000 - 0.25) < 0.01
    assert kept.min() >= 0.0 and kept.max() <= 2.0 and abs(kept.mean() - 1.0) < 0.03
    fixed = Netem(LinkImpairment(delay_s=0.3), "x")
    assert {fixed.decide() for _ in range(10)} == {0.3} and fixed.active
    assert not Netem(LinkImpairment(), "x").active


def test_delay_queue_releases_in_time_order() -> None:
    q = DelayQueue()
    out: list[tuple[bytes, tuple]] = []
    deliver = lambda data, addr: out.append((data, addr))  # noqa: E731
    q.push(2.0, deliver, b"b", ("h", 1))
    q.push(1.0, deliver, b"a", ("h", 1))
    q.push(2.0, deliver, b"c", ("h", 1))
    assert q.release(0.5) == 0 and q.next_release_s() == 1.0
    assert q.release(2.0) == 3 and [d for d, _ in out] == [b"a", b"b", b"c"]


def test_sysid_assignment_rule() -> None:
    small = assign_vehicles(6, 1, 10, 101)
    assert [s.sysid for s in small] == [1, 2, 3, 4, 5, 6, *range(101, 111)]
    assert {s.link for s in small} == {0}
    overlap = assign_vehicles(150, 1, 10, 101)  # UAV ids 1..150 would collide with 101..110
    assert [s.sysid for s in overlap[:3]] == [1, 2, 3] and overlap[-1].sysid == 160
    big = assign_vehicles(50, 1, 600, 101)
    assert [s.link for s in big].count(0) == 250 and big[-1].link == 2
    assert big[250].sysid == 1 and big[-1].sysid == 1 + 649 % 250
    keys = {(s.link, s.sysid) for s in big}
    assert len(keys) == len(big)  # (link, sysid) is unique


def test_spawn_models_are_deterministic_and_respect_constraints() -> None:
    rs = RandomSpawn(center_ned_m=(100.0, 50.0), radius_m=40.0, min_separation_m=6.0,
                     speed_min_m_s=1.0, speed_max_m_s=10.0, seed=3)  # fmt: skip
    a, b = initial_states(rs, 10), initial_states(rs, 10)
    np.testing.assert_array_equal(a.pos_ned_m, b.pos_ned_m)
    d = np.hypot(*(a.pos_ned_m[:, None, :2] - a.pos_ned_m[None, :, :2]).transpose(2, 0, 1))
    assert np.all(d[~np.eye(10, dtype=bool)] >= 6.0)
    assert np.all(np.hypot(a.pos_ned_m[:, 0] - 100, a.pos_ned_m[:, 1] - 50) <= 40.0)
    assert np.all((a.speed_m_s >= 1.0) & (a.speed_m_s <= 10.0))
    grid = initial_states(GridSpawn(spacing_m=10.0, speed_m_s=2.0, heading_deg=90.0), 9)
    assert sorted(set(grid.pos_ned_m[:, 0].tolist())) == [-10.0, 0.0, 10.0]
    np.testing.assert_allclose(grid.velocity_ne_m_s()[0], [0.0, 2.0], atol=1e-12)
    ex = initial_states(
        ExplicitSpawn(states=[{"pos_ned_m": (1, 2, -300), "speed_m_s": 120, "heading_deg": 90}]), 1
    )
    np.testing.assert_allclose(ex.uav_state()[0], [120, 0, math.pi / 2, 1, 2, -300])
    with pytest.raises(ValueError, match="min_separation_m"):
        initial_states(RandomSpawn(radius_m=1.0, min_separation_m=5.0), 5)

"""Section 6.2.5 buffers: status buffer, UGV input buffer, centre buffer, delay estimate."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.swarm.flocking.delay_buffers import (
    CentreBuffer,
    ControlInputBuffer,
    DownlinkDelayEstimator,
    FleetInputBuffer,
    StatusBuffer,
    UgvCentre,
    UgvStatus,
    brake_acceleration,
    predict_to,
)
from gcs.swarm.flocking.ugv_prediction import step_double_integrator


def _status(ids, pos, vel, stamps, active=None) -> UgvStatus:
    return UgvStatus(
        np.asarray(ids),
        np.asarray(pos, float),
        np.asarray(vel, float),
        np.asarray(stamps, float),
        None if active is None else np.asarray(active),
    )


def test_status_buffer_keeps_the_newest_by_vehicle_stamp() -> None:
    buf = StatusBuffer()
    assert buf.update(_status([1, 2], [[0, 0], [5, 5]], [[1, 0], [0, 1]], [2.0, 2.0])) == 2
    # A late report (older stamp) arriving afterwards is ignored; a newer one replaces.
    assert buf.update(_status([1, 2], [[9, 9], [6, 6]], [[0, 0], [0, 0]], [1.5, 2.5])) == 1
    snap = buf.snapshot()
    np.testing.assert_array_equal(snap.ids, [1, 2])
    np.testing.assert_array_equal(snap.pos_ne_m, [[0, 0], [6, 6]])
    np.testing.assert_array_equal(snap.stamp_s, [2.0, 2.5])
    with pytest.raises(KeyError, match="3"):
        buf.snapshot(np.array([3]))
    buf.forget(1)
    assert len(buf) == 1


def test_status_validation_names_the_field() -> None:
    with pytest.raises(ValueError, match="pos_ne_m"):
        _status([1], [[0, 0, 0]], [[0, 0]], [0.0])
    with pytest.raises(ValueError, match="non-finite"):
        _status([1], [[np.nan, 0]], [[0, 0]], [0.0])
    with pytest.raises(ValueError, match="duplicates"):
        _status([1, 1], [[0, 0], [1, 1]], [[0, 0], [0, 0]], [0.0, 0.0])


def _seq(k0: float) -> np.ndarray:
    return np.array([[k0 + i, -(k0 + i)] for i in range(4)])


def test_timed_buffer_indexes_by_time_and_falls_back_while_a_plan_is_late() -> None:
    buf = ControlInputBuffer(n_tau=3, max_length=8)
    assert buf.push(1, 0.0, 1.0, _seq(10))
    acc, pid, idx = buf.select(2.5)
    assert (pid, idx) == (1, 2)
    np.testing.assert_array_equal(acc, [12, -12])
    # Plan 2 made at t = 1 arrives at t = 2.7: from then on its element 1 applies.
    assert buf.push(2, 1.0, 1.0, _seq(20))
    acc, pid, idx = buf.select(2.7)
    assert (pid, idx) == (2, 1)
    # A plan valid only from the future does not cover now: the older one still does.
    assert buf.push(3, 5.0, 1.0, _seq(30))
    assert buf.select(3.5)[1:] == (2, 2)
    assert buf.select(5.2)[1:] == (3, 0)
    # Nothing covers t = 9.5: the rover must brake.
    assert buf.select(9.5) == (None, None, None)


def test_timed_buffer_capacity_duplicates_and_stale_plans() -> None:
    buf = ControlInputBuffer(n_tau=2, max_length=8)
    assert buf.push(5, 0.0, 1.0, _seq(0))
    assert not buf.push(5, 0.0, 1.0, _seq(0))  # duplicate
    assert buf.push(6, 1.0, 1.0, _seq(0))
    assert not buf.push(4, 0.0, 1.0, _seq(0))  # older than everything held
    assert buf.push(7, 2.0, 1.0, _seq(0))  # evicts the oldest (5)
    assert buf.held_plan_ids() == [7, 6]
    with pytest.raises(ValueError, match="acc_ne_m_s2"):
        buf.push(8, 0.0, 1.0, np.zeros((9, 2)))
    with pytest.raises(ValueError, match="dt_s"):
        buf.push(8, 0.0, 0.0, np.zeros((2, 2)))


def test_first_mode_applies_element_zero_of_the_newest_plan_whatever_its_age() -> None:
    buf = ControlInputBuffer(n_tau=3, max_length=8, mode="first")
    buf.push(1, 0.0, 1.0, _seq(10))
    assert buf.select(7.0)[1:] == (1, 0)
    np.testing.assert_array_equal(buf.select(7.0)[0], [10, -10])


def test_availability_time_models_the_downlink_delay() -> None:
    fleet = FleetInputBuffer(1, 4, 8)
    fleet.push(0, 1, 0.0, 1.0, _seq(10))
    fleet.push(0, 2, 1.0, 1.0, _seq(20), available_s=2.5)
    assert fleet.select(2.2)[2][0] == 1
    assert fleet.select(2.6)[2][0] == 2


def test_fleet_buffer_agrees_with_the_rovers_own_buffer() -> None:
    """Same rule as vehicles_sim's AccelSequenceBuffer on a random stream of late plans."""
    from vehicles_sim.autopilot.accel_buffer import AccelSequenceBuffer

    rng = np.random.default_rng(11)
    n = 5
    ours = FleetInputBuffer(n, 3, 8)
    theirs = AccelSequenceBuffer(n, 3)
    arrivals = []
    for pid in range(1, 40):
        for i in range(n):
            t_arrive = pid + rng.uniform(0.0, 2.5)
            arrivals.append((t_arrive, i, pid, rng.normal(size=(5, 2))))
    arrivals.sort(key=lambda a: a[0])
    k = 0
    for t in np.arange(0.0, 42.0, 0.02):
        while k < len(arrivals) and arrivals[k][0] <= t:
            _, i, pid, acc = arrivals[k]
            assert ours.push(i, pid, float(pid), 1.0, acc) == theirs.insert(
                i, pid, float(pid), 1.0, acc
            )
            k += 1
        a1, c1, p1, e1 = ours.select(t)
        look = theirs.lookup(t)
        np.testing.assert_array_equal(c1, look.covered)
        np.testing.assert_array_equal(p1[c1], look.plan_id[c1])
        np.testing.assert_array_equal(e1[c1], look.element[c1])
        np.testing.assert_allclose(a1, look.acc_ne_m_s2)


def test_command_brakes_when_nothing_covers_now() -> None:
    fleet = FleetInputBuffer(2, 3, 8)
    fleet.push(0, 1, 0.0, 1.0, _seq(1))
    vel = np.array([[3.0, 4.0], [30.0, 40.0]])
    acc, covered = fleet.command(0.5, vel, 10.0, 0.02)
    np.testing.assert_array_equal(covered, [True, False])
    np.testing.assert_allclose(acc[1], [-6.0, -8.0])  # full braking along -v
    np.testing.assert_allclose(brake_acceleration(np.array([[0.1, 0.0]]), 10.0, 0.02), [[-5, 0]])


def test_prediction_replays_the_plans_the_rovers_hold() -> None:
    """A 1.3 s old report carried to now by the plan sent equals the rover's own motion."""
    fleet = FleetInputBuffer(1, 3, 8)
    acc_plan = np.array([[1.0, 0.5], [-2.0, 1.0], [0.0, 3.0], [0.0, 0.0]])
    fleet.push(0, 1, 10.0, 1.0, acc_plan)
    pos, vel = np.array([0.0, 0.0]), np.array([5.0, 0.0])
    t = 10.0
    truth = []
    for _ in range(round(3.0 / 0.02)):
        k = int(np.floor((t - 10.0) / 1.0 + 1e-9))
        pos, vel = step_double_integrator(pos, vel, acc_plan[k], 0.02, 10.0, 40.0)
        t += 0.02
        truth.append((round(t, 6), pos.copy(), vel.copy()))
    stamp_t, p_s, v_s = truth[84]  # t = 11.7
    status = _status([1], [p_s], [v_s], [stamp_t])
    p, v = predict_to(status, 13.0, fleet, 10.0, 40.0)
    _, p_true, v_true = truth[149]
    np.testing.assert_allclose(p[0], p_true, atol=1e-9)
    np.testing.assert_allclose(v[0], v_true, atol=1e-9)


def test_downlink_delay_estimate_from_executed_plan_reports() -> None:
    est = DownlinkDelayEstimator(initial_s=3.0, uninformed_s=0.0)
    assert est.estimate_s() == 0.0  # no plan ids ever reported
    est.observe(_status([1], [[0, 0]], [[0, 0]], [0.5], active=[0]))
    assert est.estimate_s() == 3.0  # reports carry plan ids but no sample yet
    for pid in range(1, 21):
        est.sent(pid, float(pid))
        est.observe(
            _status(
                [1, 2],
                [[0, 0], [1, 1]],
                [[0, 0], [0, 0]],
                [pid + 2.05, pid + 2.1],
                active=[pid, pid],
            )
        )
        est.observe(_status([1], [[0, 0]], [[0, 0]], [pid + 2.2], active=[pid]))  # seen already
    assert est.samples == 40
    assert est.estimate_s() == pytest.approx(2.1, abs=1e-9)


def test_centre_buffer_newest_stamp_wins_and_prediction() -> None:
    buf = CentreBuffer()
    assert buf.estimate(1.0, predict=True) is None
    assert buf.push(UgvCentre(np.array([0.0, 0.0]), np.array([2.0, 1.0]), 5.0))
    assert not buf.push(UgvCentre(np.array([9.0, 9.0]), np.array([0.0, 0.0]), 4.0))  # late
    assert not buf.push(UgvCentre(np.array([np.nan, 0.0]), np.array([0.0, 0.0]), 6.0))
    p, _ = buf.estimate(7.0, predict=True)
    np.testing.assert_allclose(p, [4.0, 2.0])
    p, _ = buf.estimate(7.0, predict=False)
    np.testing.assert_allclose(p, [0.0, 0.0])


def test_push_rows_equals_one_push_per_row() -> None:
    rng = np.random.default_rng(0)
    one, many = (FleetInputBuffer(6, 3, 8) for _ in range(2))
    for plan_id in [1, 2, 2, 5, 3, 4, 7, 6, -1, 8]:
        rows = rng.choice(6, size=4, replace=False)
        acc = rng.normal(size=(4, int(rng.integers(1, 9)), 2))
        t0 = float(plan_id)
        expect = [one.push(int(r), plan_id, t0, 1.0, acc[k], 0.5 + t0) for k, r in enumerate(rows)]
        got = many.push_rows(rows, plan_id, t0, 1.0, acc, 0.5 + t0)
        assert got.tolist() == expect
    for name in ("plan_id", "t0_s", "dt_s", "length", "acc", "available_s"):
        np.testing.assert_array_equal(getattr(one, name), getattr(many, name))
    with pytest.raises(ValueError, match="acc_ne_m_s2"):
        many.push_rows(np.arange(2), 9, 0.0, 1.0, np.zeros((3, 2, 2)))


def test_the_replica_re_dates_plans_sent_under_an_older_delay_estimate() -> None:
    """Plans sent before the first measurement were dated with the assumed 3 s; once 1 s is
    measured the replica must take them as held 1 s after sending, as the rovers do."""
    buf = FleetInputBuffer(2, 4, 8)
    for k in range(3):
        buf.push_rows(np.arange(2), k + 1, float(k), 1.0, np.ones((2, 5, 2)), float(k) + 3.0)
    _, covered, _, _ = buf.select(1.5)
    assert not covered.any()  # the assumed 3 s: nothing held yet at 1.5 s
    buf.reestimate_availability(1.0)
    _, covered, plan, _ = buf.select(1.5)
    assert covered.all() and (plan == 1).all()  # plan 1 (sent at 0) is held from 1 s
    np.testing.assert_allclose(buf.available_s[0, :3], [1.0, 2.0, 3.0])
    assert np.isneginf(buf.available_s[0, 3])  # the empty slot stays empty

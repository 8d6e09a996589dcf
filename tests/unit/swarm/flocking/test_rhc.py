"""RHC planner: LQR known answer, the box-constrained optimizer, determinism, optimizers."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking.rhc import RhcPlanner, shift_plan
from gcs.swarm.optim.projected_lbfgs import minimize_box


def _static_leader(t_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t_rel)
    return np.zeros((*t.shape, 2)), np.zeros((*t.shape, 2))


def _moving_leader(t_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t_rel)[..., None]
    v = np.array([10.0, 5.0])
    return np.array([20.0, 20.0]) + v * t, np.broadcast_to(v, (*t.shape[:-1], 2)).copy()


def _lqr_sequence(x0: np.ndarray, c1: float, c2: float, r: float, dt: float, k: int) -> list:
    a = np.array([[1.0, dt], [0.0, 1.0]])
    b = np.array([[0.5 * dt * dt], [dt]])
    q = dt * np.diag([c1, c2])
    ru = np.array([[r * dt]])
    p = q.copy()
    gains = []
    for _ in range(k):
        kk = np.linalg.solve(ru + b.T @ p @ b, b.T @ p @ a)
        gains.append(kk)
        p = q + a.T @ p @ (a - b @ kk)
    gains.reverse()
    u, x = [], x0.copy()
    for kk in gains:
        uk = -(kk @ x)
        u.append(float(uk[0]))
        x = a @ x + b @ uk
    return u


def test_one_agent_quadratic_cost_matches_discrete_lqr() -> None:
    """J = sum_k dt (c1 |r_k|^2 + c2 |v_k|^2) / 2 + R dt sum_k |u_k|^2 / 2 is an LQR problem."""
    c1, c2, r = 1.0, 1.0, 0.3
    cfg = FlockingConfig(
        c1=c1,
        c2=c2,
        effort_weight=r,
        follow_position_scale_m=None,
        follow_velocity_scale_m_s=None,
        follow_centroid_weight=0.0,
        samples_per_step=1,
        speed_penalty_weight=0.0,
        accel_penalty_weight=0.0,
        gradient={"max_iterations": 200, "tolerance": 1e-15},
    )
    planner = RhcPlanner(cfg, accel_max_m_s2=10.0, speed_max_m_s=40.0, seed=0)
    pos, vel = np.array([[3.0, -2.0]]), np.array([[0.5, 1.0]])
    plan = planner.plan(pos, vel, _static_leader)
    for axis in range(2):
        x0 = np.array([pos[0, axis], vel[0, axis]])
        expected = _lqr_sequence(x0, c1, c2, r, cfg.period_s, cfg.horizon_steps)
        np.testing.assert_allclose(plan.acc_ne_m_s2[:, 0, axis], expected, atol=1e-6)


def test_box_optimizer_on_bounded_rosenbrock() -> None:
    def rosen(x: np.ndarray) -> tuple[float, np.ndarray]:
        f = np.sum(100 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2)
        g = np.zeros_like(x)
        g[:-1] = -400 * x[:-1] * (x[1:] - x[:-1] ** 2) - 2 * (1 - x[:-1])
        g[1:] += 200 * (x[1:] - x[:-1] ** 2)
        return float(f), g

    res = minimize_box(
        rosen,
        np.full(6, -1.2),
        np.full(6, -2.0),
        np.full(6, 2.0),
        max_iter=500,
        ftol=1e-16,
        gtol=1e-10,
    )
    np.testing.assert_allclose(res.x, 1.0, atol=1e-6)
    # With x <= 0.5 the first coordinate sits on its bound (scipy's L-BFGS-B agrees).
    res = minimize_box(
        rosen,
        np.full(4, -1.2),
        np.full(4, -2.0),
        np.full(4, 0.5),
        max_iter=500,
        ftol=1e-16,
        gtol=1e-10,
    )
    assert res.x[0] == 0.5
    np.testing.assert_allclose(res.x, [0.5, 0.26221321, 0.07797601, 0.00608026], atol=1e-6)
    assert res.fun == pytest.approx(1.6678751226630704, rel=1e-9)


def _flock(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(n)))
    pos = np.array([(14.0 * (k % side), 14.0 * (k // side)) for k in range(n)], dtype=float)
    return pos + rng.normal(0.0, 2.0, pos.shape), rng.normal(0.0, 3.0, pos.shape)


@pytest.mark.parametrize("optimizer", ["pso", "gradient", "memetic"])
def test_every_planner_is_deterministic_for_a_seed(optimizer: str) -> None:
    cfg = FlockingConfig(pso={"iterations": 10})
    pos, vel = _flock(6, 1)
    plans = []
    for seed in (3, 3, 4):
        planner = RhcPlanner(cfg, 10.0, 40.0, seed=seed, optimizer=optimizer)
        plans.append(planner.plan(pos, vel, _moving_leader).acc_ne_m_s2)
    np.testing.assert_array_equal(plans[0], plans[1])
    if optimizer == "pso":  # gradient has no randomness; memetic may end on the same polish
        assert not np.array_equal(plans[0], plans[2])


def test_optimizers_reduce_the_cost_and_memetic_never_loses_to_gradient() -> None:
    cfg = FlockingConfig()
    pos, vel = _flock(8, 2)
    costs = {}
    for name in ("pso", "gradient", "memetic"):
        planner = RhcPlanner(cfg, 10.0, 40.0, seed=0, optimizer=name)
        zero = float(planner.build_cost(pos, vel, _moving_leader).value(np.zeros((3, 8, 2))))
        res = planner.plan(pos, vel, _moving_leader)
        assert res.cost < zero
        assert np.all(np.abs(res.acc_ne_m_s2) <= 10.0 + 1e-12)
        costs[name] = res.cost
    assert costs["memetic"] <= costs["gradient"] + 1e-9
    assert costs["gradient"] < costs["pso"]  # the chapter's budget does not converge


def test_warm_start_shape_is_checked_and_shift_plan() -> None:
    planner = RhcPlanner(FlockingConfig(), 10.0, 40.0, seed=0)
    pos, vel = _flock(4, 0)
    with pytest.raises(ValueError, match="warm_start"):
        planner.plan(pos, vel, _moving_leader, warm_start=np.zeros((3, 5, 2)))
    acc = np.arange(12, dtype=float).reshape(3, 2, 2)
    shifted = shift_plan(acc, 1)
    np.testing.assert_array_equal(shifted[:2], acc[1:])
    np.testing.assert_array_equal(shifted[2], acc[2])
    with pytest.raises(ValueError, match="optimizer"):
        RhcPlanner(FlockingConfig(), 10.0, 40.0, seed=0, optimizer="nope")


@pytest.mark.parametrize("budget", [60, 200, 1600])
def test_every_optimizer_keeps_an_evaluation_budget(budget: int) -> None:
    """Equal compute: under flocking.evaluation_budget each optimizer spends at most that many
    cost evaluations on a control step, and a larger budget never ends at a worse cost."""
    cfg = FlockingConfig(evaluation_budget=budget)
    pos, vel = _flock(8, 2)
    for name in ("pso", "gradient", "memetic"):
        res = RhcPlanner(cfg, 10.0, 40.0, seed=0, optimizer=name).plan(pos, vel, _moving_leader)
        assert res.evaluations <= budget, (name, res.evaluations)
        assert res.evaluations >= 0.5 * budget or name == "gradient"  # gradient may converge
    lo = RhcPlanner(FlockingConfig(evaluation_budget=40), 10.0, 40.0, seed=0, optimizer="gradient")
    hi = RhcPlanner(FlockingConfig(evaluation_budget=400), 10.0, 40.0, seed=0, optimizer="gradient")
    assert hi.plan(pos, vel, _moving_leader).cost <= lo.plan(pos, vel, _moving_leader).cost + 1e-9


def test_box_optimizer_stops_at_its_evaluation_cap() -> None:
    calls = []

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        calls.append(1)
        return float(np.sum((x - 3.0) ** 2)), 2.0 * (x - 3.0)

    res = minimize_box(fun, np.zeros(4), np.full(4, -10.0), np.full(4, 10.0), max_fev=3)
    assert res.nfev == len(calls) <= 3 and res.message == "max_fev"

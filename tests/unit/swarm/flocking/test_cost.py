"""The RHC cost: analytic gradient vs finite differences, pruning, the horizon model."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.flocking import FlockingConfig
from gcs.swarm.closest_approach import closest_approach
from gcs.swarm.flocking.cost import HorizonCost
from gcs.swarm.flocking.pairs import candidate_pairs
from gcs.swarm.flocking.potentials import PotentialParams
from gcs.swarm.flocking.ugv_prediction import HorizonModel, step_double_integrator
from gcs.swarm.flocking.weights import CostWeights, smooth_norm


def _cost(
    cfg: FlockingConfig, pos, vel, pairs=None, samples: int = 2, kernel: str = "numpy"
) -> HorizonCost:
    model = HorizonModel.build(cfg.period_s, cfg.horizon_steps, samples)
    t = model.t_s[:, None]
    lp = np.array([20.0, 20.0]) + t * np.array([10.0, 5.0])
    lv = np.tile([10.0, 5.0], (len(t), 1))
    return HorizonCost(
        PotentialParams.from_config(cfg),
        CostWeights.from_config(cfg, 10.0, 40.0),
        model,
        pos,
        vel,
        lp,
        lv,
        pairs,
        kernel=kernel,
    )


def _fd_grad(cost: HorizonCost, u: np.ndarray, h: float = 1e-6) -> np.ndarray:
    g = np.zeros_like(u)
    for idx in np.ndindex(u.shape):
        e = np.zeros_like(u)
        e[idx] = h
        g[idx] = (cost.value(u + e) - cost.value(u - e)) / (2 * h)
    return g


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"follow_position_scale_m": None, "follow_centroid_weight": 0.0},
        {"consensus_scale_m_s": 1.0, "follow_velocity_scale_m_s": 2.0},
    ],
)
def test_gradient_matches_finite_differences(overrides: dict) -> None:
    cfg = FlockingConfig(**overrides)
    rng = np.random.default_rng(4)
    n = 9
    pos = rng.uniform(0.0, 40.0, (n, 2))
    pos[1] = pos[2] + [3.0, 1.0]  # inside the barrier
    pos[3] = pos[4] + [16.9, 0.5]  # on the bump's fall
    vel = rng.normal(0.0, 5.0, (n, 2))
    vel[0] = [45.0, 0.0]  # above the speed bound
    cost = _cost(cfg, pos, vel)
    u = rng.normal(0.0, 6.0, cost.shape)
    u[0, 0] = [12.0, 3.0]  # above the acceleration bound
    f, g = cost.value_and_grad(u)
    assert f == pytest.approx(cost.value(u))
    fd = _fd_grad(cost, u)
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-4 * max(1.0, np.abs(fd).max()) * 1e-2)


def test_batch_equals_single_evaluations() -> None:
    cfg = FlockingConfig()
    rng = np.random.default_rng(5)
    pos = rng.uniform(0.0, 40.0, (7, 2))
    vel = rng.normal(0.0, 3.0, (7, 2))
    cost = _cost(cfg, pos, vel)
    batch = rng.normal(0.0, 4.0, (5, *cost.shape))
    vals, grads = cost.value_and_grad(batch)
    for k in range(5):
        f, g = cost.value_and_grad(batch[k])
        assert vals[k] == pytest.approx(f)
        np.testing.assert_allclose(grads[k], g)
    np.testing.assert_allclose(cost.value(batch), vals)


def test_pruned_pairs_change_the_cost_by_a_constant_only() -> None:
    """Pairs beyond range + margin sit on psi_alpha's flat tail: same gradient."""
    cfg = FlockingConfig()
    rng = np.random.default_rng(6)
    side = 6
    pos = np.array([(15.0 * (k % side), 15.0 * (k // side)) for k in range(36)])
    pos += rng.normal(0.0, 1.0, pos.shape)
    vel = rng.normal(0.0, 0.5, pos.shape)
    pairs = candidate_pairs(pos, vel, cfg.range_m, cfg.pair_margin_m, cfg.horizon_s)
    full = _cost(cfg, pos, vel)
    pruned = _cost(cfg, pos, vel, pairs)
    assert len(pairs) < len(full.pairs) / 3
    u = rng.normal(0.0, 0.5, full.shape)
    u2 = rng.normal(0.0, 0.5, full.shape)
    f1, g1 = full.value_and_grad(u)
    f2, g2 = pruned.value_and_grad(u)
    np.testing.assert_allclose(g1, g2, atol=1e-9)
    assert (f1 - f2) == pytest.approx(full.value(u2) - pruned.value(u2))


def test_candidate_pairs_kdtree_equals_brute_force() -> None:
    """Both paths keep exactly the pairs whose straight-line motion comes within range +
    margin during the horizon (checked against every pair's exact closest approach), which
    includes every pair within it at the three snapshots t = 0, T/2, T."""
    rng = np.random.default_rng(7)
    pos = rng.uniform(0.0, 200.0, (120, 2))
    vel = rng.normal(0.0, 3.0, (120, 2))
    vel[5] = [40.0, 0.0]  # a fast one crosses others between snapshots
    fast = candidate_pairs(pos, vel, 18.0, 10.0, 3.0)  # KD-tree path (N >= 48)
    i, j = np.triu_indices(len(pos), k=1)
    msq, _ = closest_approach(pos[i] - pos[j], vel[i] - vel[j], np.zeros((len(i), 2)), 3.0)
    exact = {(a, b) for a, b, m in zip(i.tolist(), j.tolist(), msq, strict=True) if m <= 28.0**2}
    assert {tuple(p) for p in fast.tolist()} == exact
    snapshots = set()
    for t in (0.0, 1.5, 3.0):
        p = pos + vel * t
        d = np.linalg.norm(p[:, None] - p[None], axis=-1)
        a, b = np.nonzero(np.triu(d <= 28.0, k=1))
        snapshots |= set(zip(a.tolist(), b.tolist(), strict=True))
    assert snapshots < exact
    small = candidate_pairs(pos[:30], vel[:30], 18.0, 10.0, 3.0)  # dense path
    assert {tuple(p) for p in small.tolist()} == {(a, b) for a, b in exact if b < 30}


def test_horizon_model_matches_stepping_and_pullback_is_the_adjoint() -> None:
    model = HorizonModel.build(1.0, 3, 4)
    rng = np.random.default_rng(8)
    pos0, vel0 = rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
    acc = rng.normal(size=(1, 3, 5, 2))
    pos, vel = model.rollout(pos0, vel0, acc)
    p, v = pos0.copy(), vel0.copy()
    for s, t in enumerate(model.t_s):
        k = min(int((t - 1e-9) // 1.0), 2)
        p, v = step_double_integrator(p, v, acc[0, k], 0.25, 1e9, 1e9)
        np.testing.assert_allclose(pos[0, s], p, atol=1e-12)
        np.testing.assert_allclose(vel[0, s], v, atol=1e-12)
    w_pos, w_vel = rng.normal(size=pos.shape), rng.normal(size=vel.shape)
    dp, dv = model.rollout(np.zeros_like(pos0), np.zeros_like(vel0), acc)
    lhs = np.sum(dp * w_pos) + np.sum(dv * w_vel)
    rhs = np.sum(acc * model.pullback(w_pos, w_vel))
    assert lhs == pytest.approx(rhs)


def test_single_agent_on_the_leader_needs_no_control() -> None:
    cfg = FlockingConfig(effort_weight=0.0)
    model = HorizonModel.build(1.0, 3, 1)
    t = model.t_s[:, None]
    lead_p = np.array([5.0, 5.0]) + t * np.array([3.0, 4.0])
    lead_v = np.tile([3.0, 4.0], (3, 1))
    cost = HorizonCost(
        PotentialParams.from_config(cfg),
        CostWeights.from_config(cfg, 10.0, 40.0),
        model,
        np.array([[5.0, 5.0]]),
        np.array([[3.0, 4.0]]),
        lead_p,
        lead_v,
    )
    f, g = cost.value_and_grad(np.zeros(cost.shape))
    assert f == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.abs(g) < 1e-12)


def test_smooth_norm_limits() -> None:
    e = np.array([[30.0, 40.0]])
    q, _ = smooth_norm(e, None)
    assert q[0] == pytest.approx(1250.0)
    q, _ = smooth_norm(e, 0.01)  # the chapter's plain norm, times s
    assert q[0] / 0.01 == pytest.approx(50.0, rel=1e-3)
    q, _ = smooth_norm(np.array([[1e-3, 0.0]]), 5.0)  # quadratic near zero
    assert q[0] == pytest.approx(0.5e-6, rel=1e-4)


def test_bad_shapes_are_named() -> None:
    cfg = FlockingConfig()
    cost = _cost(cfg, np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="plans must be"):
        cost.value(np.zeros((2, 3, 2)))
    model = HorizonModel.build(1.0, 3, 2)
    with pytest.raises(ValueError, match="leader states"):
        HorizonCost(
            PotentialParams.from_config(cfg),
            CostWeights.from_config(cfg, 10.0, 40.0),
            model,
            np.zeros((3, 2)),
            np.zeros((3, 2)),
            np.zeros((3, 2)),
            np.zeros((3, 2)),
        )


def _two_agents_crossing(cfg: FlockingConfig, samples: int) -> HorizonCost:
    """Two agents 20 m apart closing at 40 m/s, 1 m off-line: they meet at t = 0.5 s, between
    the samples of a 1 s period, and are 20 m apart again at t = 1 s."""
    pos = np.array([[0.0, 0.0], [20.0, 1.0]])
    vel = np.array([[20.0, 0.0], [-20.0, 0.0]])
    return _cost(cfg, pos, vel, samples=samples)


def test_continuous_barrier_sees_a_pass_between_samples() -> None:
    only_barrier = {
        "c1": 1e-9,
        "c2": 1e-9,
        "consensus_weight": 0.0,
        "follow_centroid_weight": 0.0,
        "effort_weight": 0.0,
        "speed_penalty_weight": 0.0,
        "accel_penalty_weight": 0.0,
        "a": 1e-9,
        "b": 1e-9,
    }
    sampled = _two_agents_crossing(FlockingConfig(**only_barrier, continuous_barrier=False), 1)
    exact = _two_agents_crossing(FlockingConfig(**only_barrier), 1)
    u = np.zeros(exact.shape)
    cfg = FlockingConfig()
    # the sampled barrier sees 20 m, 60 m, 100 m: nothing
    assert sampled.value(u) == pytest.approx(0.0, abs=1e-5)
    # the continuous one: closest approach 1 m at t = 0.5 s in block 0 (blocks 1, 2 diverge)
    expected = cfg.barrier_weight * cfg.period_s * (cfg.safety_distance_m / 1.0 - 1.0) ** 2
    assert exact.value(u) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("samples", [1, 2, 5])
def test_continuous_barrier_gradient_matches_finite_differences(samples: int) -> None:
    """Exact to ~1e-7 relative on a pass between samples, with accelerations in the plan."""
    cfg = FlockingConfig()
    rng = np.random.default_rng(10 + samples)
    n = 6
    pos = rng.uniform(0.0, 30.0, (n, 2))
    vel = rng.normal(0.0, 3.0, (n, 2))
    pos[0], pos[1] = [0.0, 0.0], [20.0, 2.5]
    vel[0], vel[1] = [20.0, 0.0], [-20.0, 0.0]  # cross mid-block 0
    pos[2], pos[3] = [50.0, 50.0], [58.0, 50.0]  # close enough to enter the barrier later
    cost = _cost(cfg, pos, vel, samples=samples)
    u = rng.normal(0.0, 3.0, cost.shape)
    f, g = cost.value_and_grad(u)
    fd = _fd_grad(cost, u, h=1e-5)
    assert np.linalg.norm(g - fd) <= 1e-7 * np.linalg.norm(fd)
    sampled = _cost(FlockingConfig(continuous_barrier=False), pos, vel, samples=samples)
    assert f > sampled.value(u)  # the pass the samples miss costs something


def test_barrier_weight_zero_removes_both_barriers() -> None:
    pos = np.array([[0.0, 0.0], [20.0, 1.0]])
    vel = np.array([[20.0, 0.0], [-20.0, 0.0]])
    off = [
        _cost(FlockingConfig(barrier_weight=0.0, continuous_barrier=c), pos, vel)
        for c in (True, False)
    ]
    u = np.zeros(off[0].shape)
    assert off[0].value(u) == pytest.approx(off[1].value(u))


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"continuous_barrier": False},
        {"follow_position_scale_m": None, "follow_centroid_weight": 0.0},
        {"consensus_scale_m_s": 1.0, "follow_velocity_scale_m_s": 2.0, "consensus_weight": 0.5},
    ],
)
@pytest.mark.parametrize("samples", [1, 2, 5])
def test_compiled_kernel_equals_the_numpy_reference(overrides: dict, samples: int) -> None:
    """The fast path (kernels.py) and the reference agree to rounding on random problems
    with close pairs, passes between samples, the bump's fall and both bounds active."""
    cfg = FlockingConfig(**overrides)
    rng = np.random.default_rng(samples)
    n = 14
    pos = rng.uniform(0.0, 45.0, (n, 2))
    vel = rng.normal(0.0, 8.0, (n, 2))
    pos[1] = pos[2] + [3.0, 1.0]
    pos[3] = pos[4] + [16.9, 0.5]
    vel[0] = [45.0, 0.0]
    pairs = candidate_pairs(pos, vel, cfg.range_m, cfg.pair_margin_m, cfg.horizon_s)
    ref = _cost(cfg, pos, vel, pairs, samples=samples, kernel="numpy")
    fast = _cost(cfg, pos, vel, pairs, samples=samples, kernel="numba")
    u = rng.normal(0.0, 7.0, (5, *ref.shape))
    f_ref, g_ref = ref.value_and_grad(u)
    f_fast, g_fast = fast.value_and_grad(u)
    np.testing.assert_allclose(f_fast, f_ref, rtol=1e-12)
    np.testing.assert_allclose(g_fast, g_ref, rtol=1e-10, atol=1e-10 * np.abs(g_ref).max())
    np.testing.assert_allclose(fast.value(u), f_ref, rtol=1e-12)

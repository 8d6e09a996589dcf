"""The APF baseline (Olfati-Saber algorithm 2) against hand-computed answers."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking.apf import ApfPlanner, apf_acceleration
from gcs.swarm.flocking.potentials import PotentialParams
from gcs.swarm.flocking.ugv_prediction import clip_norm

PAIRS = np.array([[0, 1]])


def _cfg(**apf: float) -> FlockingConfig:
    return FlockingConfig(apf=apf)


def test_single_agent_is_bounded_navigational_feedback() -> None:
    cfg = _cfg(c1=2.0, c2=0.5)
    pot = PotentialParams.from_config(cfg)
    pos, vel = np.array([[30.0, 40.0]]), np.array([[1.0, 2.0]])
    lp, lv = np.array([0.0, 0.0]), np.array([3.0, 3.0])
    u = apf_acceleration(pos, vel, lp, lv, pot, cfg, np.zeros((0, 2), dtype=np.int64))
    e = pos[0] - lp
    expected = -2.0 * e / np.sqrt(1 + e @ e) - 0.5 * (vel[0] - lv)
    np.testing.assert_allclose(u[0], expected)
    assert np.linalg.norm(-2.0 * e / np.sqrt(1 + e @ e)) < 2.0  # sigma_1 bounds the pull


@pytest.mark.parametrize(("gap_m", "sign"), [(15.0, 0), (12.0, -1), (17.0, 1), (25.0, 0)])
def test_pair_force_vanishes_at_d_repels_inside_attracts_outside(gap_m: float, sign: int) -> None:
    cfg = _cfg(c1=0.0, c2=0.0, consensus_gain=0.0, barrier_gain=0.0)
    pot = PotentialParams.from_config(cfg)
    pos = np.array([[0.0, 0.0], [gap_m, 0.0]])
    u = apf_acceleration(pos, np.zeros((2, 2)), np.zeros(2), np.zeros(2), pot, cfg, PAIRS)
    np.testing.assert_allclose(u[0], -u[1], atol=1e-12)  # action = reaction
    if sign == 0:
        np.testing.assert_allclose(u, 0.0, atol=1e-9)
    else:
        assert np.sign(u[0, 0]) == sign  # agent 0 pulled toward (+) or pushed from agent 1


def test_consensus_and_barrier_terms() -> None:
    cfg = _cfg(c1=0.0, c2=0.0, potential_gain=0.0, consensus_gain=0.5, barrier_gain=0.0)
    pot = PotentialParams.from_config(cfg)
    pos = np.array([[0.0, 0.0], [15.0, 0.0]])
    vel = np.array([[0.0, 0.0], [2.0, 0.0]])
    u = apf_acceleration(pos, vel, np.zeros(2), np.zeros(2), pot, cfg, PAIRS)
    np.testing.assert_allclose(u, [[1.0, 0.0], [-1.0, 0.0]])
    cfg = _cfg(c1=0.0, c2=0.0, potential_gain=0.0, consensus_gain=0.0, barrier_gain=10.0)
    near = np.array([[0.0, 0.0], [5.0, 0.0]])
    u = apf_acceleration(near, np.zeros((2, 2)), np.zeros(2), np.zeros(2), pot, cfg, PAIRS)
    assert u[0, 0] < 0.0 < u[1, 0]  # pushed apart below the safety distance


def test_planner_rolls_the_law_forward() -> None:
    cfg = FlockingConfig()
    planner = ApfPlanner(cfg, accel_max_m_s2=10.0, speed_max_m_s=40.0)
    pos = np.array([[0.0, 0.0], [14.0, 0.0], [7.0, 12.0]])
    vel = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])

    def leader(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.asarray(t)[..., None]
        return np.array([50.0, 0.0]) + t * np.array([5.0, 0.0]), np.tile([5.0, 0.0], t.shape)

    res = planner.plan(pos, vel, leader, steps=4)
    assert res.acc_ne_m_s2.shape == (4, 3, 2)
    pairs = np.array([[0, 1], [0, 2], [1, 2]])
    first = apf_acceleration(
        pos, vel, np.array([50.0, 0.0]), np.array([5.0, 0.0]), planner.potential, cfg, pairs
    )
    np.testing.assert_allclose(res.acc_ne_m_s2[0], clip_norm(first, 10.0))
    assert np.all(np.linalg.norm(res.acc_ne_m_s2, axis=-1) <= 10.0 + 1e-12)
    again = planner.plan(pos, vel, leader, steps=4)
    np.testing.assert_array_equal(res.acc_ne_m_s2, again.acc_ne_m_s2)

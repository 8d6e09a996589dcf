"""The virtual leader's planned path: straight legs and exact arcs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.flocking import LeaderConfig, LeaderLeg
from gcs.swarm.flocking.leader import LeaderPath


def test_straight_leader() -> None:
    path = LeaderPath.from_config(LeaderConfig(start_ned_m=(1020.0, 1020.0), speed_m_s=25.0))
    pos, vel = path.state(np.array([0.0, 10.0]))
    step = 25.0 * 10.0 / math.sqrt(2.0)
    np.testing.assert_allclose(pos, [[1020.0, 1020.0], [1020.0 + step, 1020.0 + step]])
    np.testing.assert_allclose(vel[1], [25.0 / math.sqrt(2.0)] * 2)
    np.testing.assert_allclose(path.acceleration(5.0), [0.0, 0.0], atol=1e-12)


def test_ninety_degree_turn_is_an_exact_arc() -> None:
    cfg = LeaderConfig(
        start_ned_m=(0.0, 0.0),
        speed_m_s=20.0,
        heading_deg=0.0,
        legs=[LeaderLeg(duration_s=10.0), LeaderLeg(duration_s=30.0, turn_rate_deg_s=3.0)],
    )
    path = LeaderPath.from_config(cfg)
    radius = 20.0 / math.radians(3.0)
    pos, vel = path.state(np.array([10.0, 40.0, 50.0]))
    np.testing.assert_allclose(pos[0], [200.0, 0.0])
    np.testing.assert_allclose(pos[1], [200.0 + radius, radius], atol=1e-9)  # quarter circle
    np.testing.assert_allclose(vel[1], [0.0, 20.0], atol=1e-12)  # now heading east
    np.testing.assert_allclose(pos[2], [200.0 + radius, radius + 200.0], atol=1e-9)
    acc = path.acceleration(25.0)
    assert np.linalg.norm(acc) == pytest.approx(20.0 * math.radians(3.0))
    t = np.linspace(0.0, 60.0, 6001)
    p, _ = path.state(t)
    assert np.max(np.linalg.norm(np.diff(p, axis=0), axis=-1)) < 20.0 * 0.01 + 1e-9  # continuous


def test_leg_speed_change_and_time_before_start() -> None:
    cfg = LeaderConfig(
        start_ned_m=(0.0, 0.0),
        speed_m_s=10.0,
        heading_deg=90.0,
        legs=[LeaderLeg(duration_s=5.0, speed_m_s=20.0)],
    )
    path = LeaderPath.from_config(cfg)
    pos, vel = path.state(np.array([-3.0, 5.0, 6.0]))
    np.testing.assert_allclose(pos[0], [0.0, 0.0])
    np.testing.assert_allclose(pos[1], [0.0, 100.0], atol=1e-9)
    np.testing.assert_allclose(vel[2], [0.0, 20.0], atol=1e-9)  # the last speed carries on

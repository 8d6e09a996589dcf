"""The feasible random spawn: every pair stays apart while all brake; overfull requests fail."""

from __future__ import annotations

import time

import numpy as np
import pytest

from gcs.config.vehicles import RandomSpawn, random_spawn_capacity
from vehicles_sim.spawn import braking_separation_sq, initial_states


def _brake_all(pos: np.ndarray, vel: np.ndarray, a: float, dt: float = 1e-3) -> float:
    """Closest pair while every vehicle brakes to a stop, by small time steps."""
    p, v = pos.copy(), vel.copy()
    i, j = np.triu_indices(len(p), k=1)
    best = np.inf
    while True:
        best = min(best, float(np.min(np.linalg.norm(p[i] - p[j], axis=-1))))
        speed = np.linalg.norm(v, axis=-1)
        if speed.max() <= 0.0:
            return best
        dec = np.minimum(a * dt, speed)
        v_new = v - (dec / np.maximum(speed, 1e-300))[:, None] * v
        p = p + 0.5 * (v + v_new) * dt
        v = v_new


def test_braking_separation_known_answers() -> None:
    # head-on at 10 m/s each from 20 m, both braking at 10 m/s^2: each stops after 5 m
    m = braking_separation_sq(
        np.array([0.0, 0.0]), np.array([10.0, 0.0]), np.array([[20.0, 0.0]]),
        np.array([[-10.0, 0.0]]), 10.0,
    )  # fmt: skip
    assert np.sqrt(m[0]) == pytest.approx(10.0)
    # one standing, one closing at 10 m/s from 8 m: stops 3 m short
    m = braking_separation_sq(
        np.array([0.0, 0.0]), np.zeros(2), np.array([[8.0, 0.0]]), np.array([[-10.0, 0.0]]), 10.0
    )
    assert np.sqrt(m[0]) == pytest.approx(3.0)
    # parallel at the same speed: the gap never changes
    m = braking_separation_sq(
        np.array([0.0, 0.0]), np.array([5.0, 0.0]), np.array([[0.0, 4.0]]),
        np.array([[5.0, 0.0]]), 10.0,
    )  # fmt: skip
    assert np.sqrt(m[0]) == pytest.approx(4.0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_feasible_spawn_keeps_every_pair_apart_while_all_brake(seed: int) -> None:
    spawn = RandomSpawn(
        center_ned_m=(1000.0, 1000.0), radius_m=40.0, min_separation_m=7.5,
        braking_accel_m_s2=10.0, speed_max_m_s=10.0, seed=seed,
    )  # fmt: skip
    a, b = initial_states(spawn, 10), initial_states(spawn, 10)
    np.testing.assert_array_equal(a.pos_ned_m, b.pos_ned_m)
    np.testing.assert_array_equal(a.speed_m_s, b.speed_m_s)
    assert np.all(np.hypot(a.pos_ned_m[:, 0] - 1000.0, a.pos_ned_m[:, 1] - 1000.0) <= 40.0)
    assert np.all((a.speed_m_s >= 0.0) & (a.speed_m_s <= 10.0))
    assert _brake_all(a.pos_ned_m[:, :2], a.velocity_ne_m_s(), 10.0) >= 7.5 - 1e-6


def test_the_old_tight_spawn_breaks_the_rule() -> None:
    """Without the braking rule (tight_spawn.toml's spawn) some seeds start pairs that
    come inside 7.5 m even when everyone brakes: the rule is doing something."""
    worst = min(
        _brake_all(s.pos_ned_m[:, :2], s.velocity_ne_m_s(), 10.0)
        for s in (
            initial_states(
                RandomSpawn(radius_m=40.0, min_separation_m=6.0, speed_max_m_s=10.0, seed=k), 10
            )
            for k in range(10)
        )
    )
    assert worst < 7.5


def test_overfull_and_unsatisfiable_requests_fail_fast_naming_the_fields() -> None:
    spawn = RandomSpawn(
        radius_m=40.0, min_separation_m=7.5, braking_accel_m_s2=10.0, speed_max_m_s=10.0
    )
    cap = random_spawn_capacity(40.0, 7.5)
    assert cap is not None and cap < 100
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=rf"radius_m = 40.0.*holds at most {cap}"):
        initial_states(spawn, 1000)
    with pytest.raises(ValueError, match="enlarge radius_m or lower speed_max_m_s"):
        initial_states(spawn, cap)  # fits by separation alone, not with the speeds
    assert time.perf_counter() - t0 < 5.0  # bounded attempts: it never hangs

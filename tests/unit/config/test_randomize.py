"""Per-seed UAV spawns and misspecified search priors (gcs.config.randomize)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config import ScenarioError, load_scenario

UAV = ["uav.randomize.paper_seed=0"]
INFORMATIVE = ['world.randomize.prior="informative"']


def _uav(seed: int, extra: list[str] | None = None) -> list:
    sc = load_scenario("heterogeneous", [*UAV, *(extra or []), f"seed={seed}"])
    return sc.uav.spawn.states  # type: ignore[union-attr]


def test_uav_spawn_stays_in_its_documented_bounds() -> None:
    centre = np.array(load_scenario("heterogeneous").ugv.spawn.center_ned_m)  # type: ignore[union-attr]
    for seed in range(1, 30):
        states = _uav(seed)
        assert len(states) == 6
        pos = np.array([s.pos_ned_m for s in states])
        dist = np.hypot(*(pos[:, :2] - centre).T)
        assert np.all((dist >= 1000.0) & (dist <= 3000.0))
        assert np.all((-pos[:, 2] >= 1000.0) & (-pos[:, 2] <= 1500.0))
        assert all(120.0 <= s.speed_m_s <= 180.0 for s in states)
        heads = [s.heading_deg for s in states]
        gaps = [
            abs((a - b + 180.0) % 360.0 - 180.0) for i, a in enumerate(heads) for b in heads[:i]
        ]
        assert min(gaps) >= 20.0
        alts = -pos[:, 2]
        assert min(abs(a - b) for i, a in enumerate(alts) for b in alts[:i]) >= 50.0


def test_uav_spawn_is_seeded_and_the_paper_seed_keeps_the_paper_states() -> None:
    assert _uav(7) == _uav(7)
    assert _uav(7) != _uav(8)
    paper = load_scenario("heterogeneous").uav.spawn.states  # type: ignore[union-attr]
    assert _uav(0) == paper
    # the fleet process loads the same file + overrides + seed: the same states
    assert (
        load_scenario("heterogeneous", [*UAV, "seed=7"]).uav
        == load_scenario("heterogeneous", [*UAV, "seed=7"]).uav
    )


def test_uav_randomize_errors_name_the_field() -> None:
    with pytest.raises(ScenarioError, match="speed_m_s"):
        load_scenario("heterogeneous", [*UAV, "uav.randomize.speed_m_s=[50.0, 150.0]"])
    with pytest.raises(ScenarioError, match="distance_m"):
        load_scenario("heterogeneous", [*UAV, "uav.randomize.distance_m=[3000.0, 1000.0]"])


def _world(seed: int, extra: list[str]) -> tuple[list, list]:
    sc = load_scenario("search", [*INFORMATIVE, *extra, f"seed={seed}"])
    assert sc.world is not None and sc.search is not None
    return sc.world.targets, sc.search.prior


@pytest.mark.parametrize("k", [1.0, 3.0])
def test_prior_offset_puts_each_blob_k_sigma_from_the_truth(k: float) -> None:
    truth0, prior0 = _world(11, [])
    truth, prior = _world(11, [f"world.randomize.prior_offset_sigma={k}"])
    assert truth == truth0  # the truth never changes, only what the control center is told
    for t, b in zip(truth, prior, strict=True):
        d = math.dist(t.pos_ne_m, b.center_ne_m)
        assert d == pytest.approx(k * b.sigma_m, rel=1e-9)
    assert [b.sigma_m for b in prior] == [b.sigma_m for b in prior0]


def test_wrong_motion_and_unannounced_targets() -> None:
    truth, prior0 = _world(5, [])
    _, wrong = _world(5, ["world.randomize.wrong_motion=5"])
    for t, b in zip(truth, wrong, strict=True):
        if t.motion == "deterministic":
            assert b.motion == "deterministic"
            gap = (b.heading_deg - t.heading_deg) % 360.0
            assert gap == pytest.approx(180.0)
        else:
            assert b.motion != t.motion
    _, fewer = _world(5, ["world.randomize.unannounced=2"])
    assert [b.id for b in fewer] == [b.id for b in prior0[:3]]


def test_misspecification_needs_the_informative_prior() -> None:
    with pytest.raises(ScenarioError, match="informative"):
        load_scenario(
            "search", ['world.randomize.prior="uniform"', "world.randomize.unannounced=1"]
        )
    with pytest.raises(ScenarioError, match="exceeds targets"):
        load_scenario("search", [*INFORMATIVE, "world.randomize.wrong_motion=6"])

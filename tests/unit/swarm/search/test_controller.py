"""SearchController: the mission logic both engines share (inputs, plans, accessors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.scenario import Scenario
from gcs.swarm.search.controller import (
    SearchController,
    UavSearchState,
    search_turn_radius_m,
)
from gcs.swarm.search.track_plan import TrackPlan, track_velocity_command


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario("search")


def _controller(sc: Scenario, seed: int = 0) -> SearchController:
    w = sc.world
    assert w is not None and sc.search is not None
    return SearchController(sc.search, w.area, w.threats, w.sensor, sc.uav, seed)


def _states(sc: Scenario) -> dict[int, UavSearchState]:
    return {
        k + 1: UavSearchState((s.pos_ned_m[0], s.pos_ned_m[1]), math.radians(s.heading_deg), 100.0)
        for k, s in enumerate(sc.uav.spawn.states)  # type: ignore[union-attr]
    }


def test_decide_plans_every_uav_within_the_turn_limit(scenario: Scenario) -> None:
    ctrl = _controller(scenario)
    plans = ctrl.decide(0.0, _states(scenario))
    assert sorted(plans) == [1, 2, 3, 4]
    r_min = search_turn_radius_m(scenario.search, scenario.uav)  # type: ignore[arg-type]
    assert r_min == 2000.0
    for plan in plans.values():
        assert plan.horizon == 5
        assert plan.step_m == pytest.approx(2000.0)
        assert max(abs(d) for d in plan.dpsi_rad) <= plan.step_m / r_min + 1e-12
    alts = sorted(p.altitude_m for p in plans.values())
    assert alts == [1000.0, 1050.0, 1100.0, 1150.0]  # one altitude layer per UAV


def test_plan_pose_is_continuous_and_hits_its_track_points() -> None:
    plan = TrackPlan(
        uav_id=1,
        issued_s=10.0,
        start_ne_m=(0.0, 0.0),
        start_heading_rad=0.0,
        dpsi_rad=(0.5, -0.3, 0.0),
        step_m=2000.0,
        speed_m_s=100.0,
        altitude_m=1000.0,
        turn_radius_m=2000.0,
    )
    for k in range(3):
        pos, psi = plan.pose_at(10.0 + 20.0 * (k + 1))
        assert pos == pytest.approx(plan.points_ne_m[k], abs=1e-6)
        assert psi == pytest.approx(plan.headings_rad[k])
    ts = np.arange(10.0, 10.0 + 120.0, 0.5)
    pts = np.array([plan.pose_at(t)[0] for t in ts])
    speed = np.linalg.norm(np.diff(pts, axis=0), axis=1) / 0.5
    assert speed == pytest.approx(100.0, rel=2e-3)  # chords of arcs: never faster than v


def test_velocity_command_follows_and_corrects() -> None:
    plan = TrackPlan(
        uav_id=1,
        issued_s=0.0,
        start_ne_m=(0.0, 0.0),
        start_heading_rad=0.0,
        dpsi_rad=(0.0, 0.0),
        step_m=2000.0,
        speed_m_s=100.0,
        altitude_m=1000.0,
        turn_radius_m=2000.0,
    )
    on = track_velocity_command(plan, np.array([500.0, 0.0]), 5.0)
    assert on == pytest.approx([100.0, 0.0])
    right = track_velocity_command(plan, np.array([500.0, 300.0]), 5.0)
    assert right[1] < 0.0  # east of the track: steer back west
    assert math.degrees(abs(math.atan2(right[1], right[0]))) < 60.0 + 1e-9


def test_ingest_rejects_malformed_input_and_counts_it(scenario: Scenario) -> None:
    ctrl = _controller(scenario)
    before = ctrl.probability().copy()
    for args in [
        ((np.nan, 0.0), [1, 2], [True, False]),
        ((0.0, 0.0), [1, 2], [True]),
        ((0.0, 0.0), [1, 10_000], [True, False]),
    ]:
        with pytest.raises(ValueError):
            ctrl.ingest(1, 0.0, *args)
    assert ctrl.rejected == 3
    assert np.array_equal(ctrl.probability(), before)
    assert ctrl.coverage_fraction() == 0.0


def test_layers_and_detections_from_observations_only(scenario: Scenario) -> None:
    ctrl = _controller(scenario)
    area = scenario.world.area  # type: ignore[union-attr]
    cells = area.disc_cells((20000.0, 20000.0), 1000.0)
    hit = area.cell_of([[20250.0, 20250.0]])[0]
    for k in range(8):
        ctrl.ingest(1, float(k), (20000.0, 20000.0), cells, cells == hit)
    for layer in (ctrl.probability(), ctrl.certainty(), ctrl.hormone_map(), ctrl.observed()):
        assert layer.shape == (100, 100)
    dets = ctrl.detections()
    assert len(dets) == 1 and dets[0].cell == hit
    i, j = divmod(int(hit), 100)
    assert ctrl.probability()[i, j] > 0.95
    assert ctrl.certainty()[i, j] == pytest.approx(1 - 0.1**8)
    assert ctrl.coverage_fraction() == pytest.approx(len(cells) / ctrl.searchable.sum())
    assert ctrl.tracks()[1].shape == (8, 3)


def test_a_prior_target_is_pursued_for_a_bounded_total_time(scenario: Scenario) -> None:
    # one prior target in the middle that is never found (no observations arrive): each UAV
    # gives it up after pursue_max_s, and after pursue_total_max_s of pursuit by anyone it is
    # left to the sweeps instead of being handed from UAV to UAV
    assert scenario.search is not None
    blob = {"id": "TX", "center_ne_m": (25000.0, 25000.0), "sigma_m": 500.0}
    cfg = scenario.search.model_validate(
        {
            **scenario.search.model_dump(),
            "prior": [blob],
            "pursue_eta_s": 0.0,
            "pursue_max_s": 100.0,
            "pursue_total_max_s": 200.0,
        }
    )
    sc = scenario.model_copy(update={"search": cfg})
    ctrl = _controller(sc)
    states = _states(sc)
    chase: dict[int, int] = {}
    pursuing = []
    for k in range(30):
        ctrl.decide(20.0 * k, states)
        now = [i for i, m in ctrl.modes.items() if m == "pursue"]
        pursuing.append(len(now))
        for i in now:
            chase[i] = chase.get(i, 0) + 1
    period = cfg.decision_period_s
    assert sum(pursuing) > 0, "nobody pursued the prior target"
    assert max(pursuing) == 1  # one UAV per target
    assert sum(pursuing) * period <= cfg.pursue_total_max_s + 2 * period
    assert all(n * period <= cfg.pursue_max_s + 2 * period for n in chase.values())
    assert len(chase) >= 2  # handed over once, then given up
    assert pursuing[-5:] == [0] * 5

"""The search mission in the direct engine: paper scenario end to end, determinism, baselines."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.randomize import randomized_search_scenario
from gcs.engines.direct_search import run_direct_search
from gcs.engines.results import SEARCH_SUMMARY_KEYS, read_results
from gcs.swarm.safety import SAFETY_UAV_KEYS

# 4 UAVs x 2 km swath x 0.1 km/s; plus the 4 initial footprints (pi km^2 each) and a
# discretization allowance: a cell counts when its centre is under the footprint, so the
# counted area of a 2 km swath can reach (2 km + one cell diagonal) wide.
RATE_KM2_S = 4 * 2.0 * 0.1
SLACK = (2.0 + 2 * 0.5 * math.sqrt(2)) / 2.0


def _assert_physical_bound(series: dict, searchable_km2: float) -> None:
    t = np.asarray(series["t_s"])
    area = np.asarray(series["coverage_fraction"]) * searchable_km2
    assert np.all(area <= SLACK * RATE_KM2_S * t + 4 * math.pi * SLACK + 1e-9)
    assert np.all(np.diff(area) >= 0.0)


@pytest.mark.slow
def test_paper_scenario_two_hours_finds_all_targets_safely(tmp_path) -> None:  # type: ignore[no-untyped-def]
    sc = load_scenario("search")
    run = run_direct_search(sc, flight="3dof")
    s = run.summary
    assert set(s) == {*SEARCH_SUMMARY_KEYS, "safety_samples", "safety_span_s", *SAFETY_UAV_KEYS}
    assert s["targets_found"] == 5
    assert all(v is not None for v in s["target_first_detection_s"].values())
    assert s["threat_violations"] == 0
    assert s["false_detections"] == 0
    # no two UAVs within 150 m horizontally and 100 m vertically at any physics step
    assert s["safety_uav_losses"] == 0 and s["safety_samples"] == round(7200 * 2.0) + 1
    assert {"1800", "3600", "7200"} <= set(s["coverage_fraction"])
    assert s["coverage_fraction"]["7200"] > 0.95
    assert run.controller is not None
    searchable_km2 = float(run.controller.searchable.sum()) * 0.25
    _assert_physical_bound(run.series, searchable_km2)
    # 2 h at 100 m/s per UAV
    assert s["path_length_m"] == pytest.approx(4 * 100.0 * 7200.0, rel=0.01)
    doc = read_results(run.write(tmp_path))
    assert doc["engine"] == "direct" and doc["scenario"] == "search"
    assert doc["summary"]["targets_found"] == 5


def test_direct_search_is_deterministic_for_a_seed() -> None:
    sc = load_scenario("search")
    a = run_direct_search(sc, seed=3, duration_s=300.0, flight="3dof")
    b = run_direct_search(sc, seed=3, duration_s=300.0, flight="3dof")
    assert a.series == b.series
    assert {k: v for k, v in a.summary.items() if k != "decision_ms_median"} == {
        k: v for k, v in b.summary.items() if k != "decision_ms_median"
    }


@pytest.mark.parametrize("planner", ["lawnmower", "greedy", "random"])
def test_baselines_fly_without_violations(planner: str) -> None:
    sc = load_scenario("search", [f"search.planner={planner}"])
    run = run_direct_search(sc, seed=2, duration_s=600.0, flight="kinematic")
    assert run.summary["threat_violations"] == 0
    assert run.controller is not None
    _assert_physical_bound(run.series, float(run.controller.searchable.sum()) * 0.25)
    assert run.summary["coverage_fraction"]["600"] > 0.05


@pytest.mark.parametrize("prior", ["informative", "uniform"])
def test_randomized_worlds_draw_targets_from_the_prior(prior: str) -> None:
    base = load_scenario("search")
    a = randomized_search_scenario(base, prior, 7)  # type: ignore[arg-type]
    b = randomized_search_scenario(base, prior, 7)  # type: ignore[arg-type]
    assert a == b
    assert a.world is not None and a.search is not None
    assert len(a.world.targets) == 5
    if prior == "informative":
        assert len(a.search.prior) == 5
        for t, blob in zip(a.world.targets, a.search.prior, strict=True):
            d = math.dist(t.pos_ne_m, blob.center_ne_m)
            assert d < 5 * blob.sigma_m
    else:
        assert a.search.prior == []
    run = run_direct_search(a, seed=7, duration_s=200.0, flight="kinematic")
    assert run.summary["threat_violations"] == 0

"""Each planner option does what its name says: hand-computed cell values, footprint sums,
hormone layer, prior bump, and the DE-free optimizer."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.search import PriorBlob, SearchConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.search.controller import SearchController, UavSearchState
from gcs.swarm.search.de_rhc import DeRhcPlanner, manoeuvre_library
from gcs.swarm.search.map import SearchMap, prior_bump
from gcs.swarm.search.objective import evaluate
from tests.unit.swarm.search.test_de_rhc import AREA, _problem, _union_brute_force

BAD_WEATHER = ThreatZone(
    id="B", kind="bad_weather", polygon_ne_m=[(0, 0), (0, 30000), (5000, 30000), (5000, 0)]
)


def _controller(sets: list[str]) -> SearchController:
    sc = load_scenario("search", ["search.prior=[]", "search.prior_p=0.001", *sets])
    assert sc.search is not None
    return SearchController(sc.search, AREA, [BAD_WEATHER], SensorConfig(), sc.uav, 0)


def _first_problem(ctrl: SearchController) -> tuple[np.ndarray, np.ndarray]:
    pos = np.array([[15000.0, 15000.0]])
    ctrl.decide(0.0, {1: UavSearchState((15000.0, 15000.0), 0.0)})  # sets up the guidance
    problem, _ = ctrl._problem(20.0, pos, np.zeros(1), np.full(1, ctrl.speed_m_s))
    return problem.cell_value, problem.hormone


def test_de_rhc_scores_cells_by_the_chapters_p_terms_only() -> None:
    # 6.43 + 6.44 at the start (chi = 0): w1 p + w2 (1 - chi) p = 2 * prior_p everywhere,
    # bad weather or not; no coverage reward
    value, _ = _first_problem(_controller(["search.planner=de-rhc"]))
    inside = AREA.cell_of(np.array([[2000.0, 2000.0]]))[0]
    outside = AREA.cell_of(np.array([[20000.0, 2000.0]]))[0]
    assert value[inside] == pytest.approx(2 * 0.001)
    assert value[outside] == pytest.approx(2 * 0.001)


def test_target_reward_pd_p_weighs_jt_by_the_detection_probability() -> None:
    value, _ = _first_problem(_controller(["search.planner=de-rhc", "search.target_reward=pd_p"]))
    bw = AREA.cell_of(np.array([[2000.0, 2000.0]]))[0]  # Pd 0.5 in bad weather, 0.9 outside
    clear = AREA.cell_of(np.array([[20000.0, 2000.0]]))[0]
    assert value[bw] == pytest.approx(0.001 * (0.5 + 1.0))
    assert value[clear] == pytest.approx(0.001 * (0.9 + 1.0))


def test_coverage_reward_adds_w_cov_per_unobserved_cell() -> None:
    value, _ = _first_problem(
        _controller(["search.planner=de-rhc", "search.coverage_reward=true", "search.w_edge=0"])
    )
    clear = AREA.cell_of(np.array([[20000.0, 2000.0]]))[0]
    assert value[clear] == pytest.approx(2 * 0.001 + 0.01)


@pytest.mark.parametrize("hormones", [True, False])
def test_hormones_option_switches_the_jc1_layer(hormones: bool) -> None:
    ctrl = _controller(["search.planner=de-rhc", f"search.hormones={str(hormones).lower()}"])
    cells = AREA.disc_cells((15000.0, 15000.0), 1000.0)
    ctrl.ingest(1, 0.0, (15000.0, 15000.0), cells, np.zeros(len(cells), dtype=bool))
    _, hormone = _first_problem(ctrl)
    assert np.any(hormone != 0.0) == hormones
    assert np.any(ctrl.hormone_map() != 0.0)  # the field itself is kept (and shown) either way


@pytest.mark.parametrize("backend", ["compiled", "numpy"])
def test_per_uav_footprint_sums_each_uavs_own_union(backend: str) -> None:
    # two UAVs 500 m apart on parallel lanes share most cells: per_uav counts them twice
    pr = _problem([(10000.0, 10000.0), (10000.0, 10500.0)], [0.0, 0.0])
    pr = replace(pr, cell_value=np.random.default_rng(1).random(AREA.n_cells), backend=backend)
    u = np.concatenate([np.zeros((1, 10)), np.random.default_rng(2).uniform(-1, 1, (8, 10))])
    per = replace(pr, weights=replace(pr.weights, footprint_union=False))
    ev_union, ev_per = evaluate(pr, u), evaluate(per, u)
    singles = []
    for i in range(2):
        sub = replace(
            pr,
            pos_ne_m=pr.pos_ne_m[i : i + 1],
            heading_rad=pr.heading_rad[i : i + 1],
            speed_m_s=pr.speed_m_s[i : i + 1],
            step_m=pr.step_m[i : i + 1],
            terminal=pr.terminal[i : i + 1],
        )
        singles.append(_union_brute_force(sub, u[:, 5 * i : 5 * i + 5]))
    assert ev_per.reward == pytest.approx(singles[0] + singles[1], rel=1e-12)
    assert ev_per.j_uav[:, 0] == pytest.approx(singles[0], rel=1e-12)  # weights 0: J = reward
    assert ev_union.reward == pytest.approx(_union_brute_force(pr, u), rel=1e-12)
    assert np.all(ev_per.reward > ev_union.reward)


def test_prior_bump_spreads_the_blob_weight_over_the_free_cells() -> None:
    area = AreaConfig(cells_x=40, cells_y=40, cell_size_m=500.0)
    blocked = np.zeros(area.n_cells, dtype=bool)
    blocked[:40] = True  # the first row is a zone
    blob = PriorBlob(center_ne_m=(5250.0, 7250.0), sigma_m=800.0, weight=0.8)
    q = prior_bump(blob, area, blocked)
    assert q.sum() == pytest.approx(0.8)
    assert int(np.argmax(q)) == int(area.cell_of(np.array([[5250.0, 7250.0]]))[0])
    assert not q[blocked].any()
    # the next cell north: density ratio exp(-500^2 / (2 sigma^2)) to the centre cell
    c = int(np.argmax(q))
    assert q[c + 40] / q[c] == pytest.approx(math.exp(-(500.0**2) / (2 * 800.0**2)))


def test_bump_prior_model_puts_the_blob_into_p_and_keeps_no_particles() -> None:
    area = AreaConfig(cells_x=40, cells_y=40, cell_size_m=500.0)
    blob = PriorBlob(
        center_ne_m=(10000.0, 10000.0), sigma_m=1000.0, motion="random_tour", speed_m_s=3.0
    )
    cfg = SearchConfig(prior_p=0.001, prior=[blob], prior_model="bump")
    m = SearchMap(cfg, area, [], SensorConfig(), np.random.default_rng(0))
    q = prior_bump(blob, area, np.zeros(area.n_cells, dtype=bool))
    assert m.targets == []
    assert m.probability_flat() == pytest.approx(1.0 - 0.999 * (1.0 - q))
    mass = m.prior_mass()
    assert mass is not None and mass.sum() == pytest.approx(
        float(np.sum(m.p_static - 0.001)), rel=1e-12
    )
    before = m.probability_flat().copy()
    m.advance(600.0)  # the bump does not move (the chapter's map has no target motion)
    assert np.array_equal(m.probability_flat(), before)


def test_optimizer_none_flies_the_best_library_manoeuvre_without_a_de() -> None:
    # value only east of the UAV (compass heading 0 = north): the best plan turns right; with
    # no DE the plan must be one of the library's rows (or the zero guide)
    value = np.zeros(AREA.n_cells)
    centers = AREA.cell_centers_ne_m()
    value[(centers[:, 1] > 12000.0) & (np.abs(centers[:, 0] - 12000.0) < 3000.0)] = 1.0
    pr = _problem([(10000.0, 10000.0)], [0.0], value=value)
    planner = DeRhcPlanner(SearchConfig().de, np.random.default_rng(0), optimizer="none")
    res = planner.plan(pr, None, np.zeros((1, 5)))
    lib = manoeuvre_library(5)
    assert any(np.array_equal(res.u[0], row) for row in lib)
    scores = evaluate(pr, lib).penalized_cost()
    assert np.array_equal(res.u[0], lib[int(np.argmin(scores))])
    assert res.u[0, 0] > 0.0  # a right turn first
    # the RNG is not touched: the same plan for any seed
    other = DeRhcPlanner(SearchConfig().de, np.random.default_rng(9), optimizer="none")
    assert np.array_equal(other.plan(pr, None, np.zeros((1, 5))).u, res.u)

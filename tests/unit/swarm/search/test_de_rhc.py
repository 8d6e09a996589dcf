"""The DE-RHC objective and planners: errata fixes, constraints, determinism."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.search import SearchConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.search.controller import SearchController, UavSearchState
from gcs.swarm.search.de_rhc import DeRhcPlanner
from gcs.swarm.search.geometry import ForbiddenRaster, SwathStencil
from gcs.swarm.search.objective import (
    ObjectiveWeights,
    SearchProblem,
    candidate_tracks,
    evaluate,
    violations,
)

AREA = AreaConfig(cells_x=60, cells_y=60, cell_size_m=500.0)
R_MIN = 2000.0
ZONE = ThreatZone(
    id="F",
    kind="no_fly",
    polygon_ne_m=[(14000.0, 8000.0), (14000.0, 22000.0), (20000.0, 22000.0), (20000.0, 8000.0)],
)


def _problem(
    pos: list[tuple[float, float]],
    heading: list[float],
    value: np.ndarray | None = None,
    hormone: np.ndarray | None = None,
    threats: list[ThreatZone] | None = None,
    w3: float = 0.0,
) -> SearchProblem:
    n = len(pos)
    weights = ObjectiveWeights(
        w3=w3, w4=0.0, alpha_c=1.0, r0=1.0, turn_cost_s_per_rad=0.0, footprint_diameter_m=2000.0
    )
    return SearchProblem(
        area=AREA,
        cell_value=np.ones(AREA.n_cells) if value is None else value,
        hormone=np.zeros(AREA.n_cells) if hormone is None else hormone,
        terminal=np.zeros((n, AREA.n_cells)),
        raster=ForbiddenRaster.build(AREA, threats or [], 1000.0, 300.0, 4000.0),
        swath=SwathStencil.build(1000.0, 500.0),
        pos_ne_m=np.asarray(pos, dtype=float),
        heading_rad=np.asarray(heading, dtype=float),
        speed_m_s=np.full(n, 100.0),
        step_m=np.full(n, 2000.0),
        turn_radius_m=R_MIN,
        horizon=5,
        samples_per_step=4,
        weights=weights,
    )


def _union_brute_force(problem: SearchProblem, u: np.ndarray) -> np.ndarray:
    tr = candidate_tracks(problem, u)
    cells, ok = problem.swath.path_cells(tr.samples_ne_m, AREA)
    b = len(u)
    cells, ok = cells.reshape(b, -1), ok.reshape(b, -1)
    return np.array([problem.cell_value[np.unique(cells[k][ok[k]])].sum() for k in range(b)])


def test_reward_is_the_union_of_all_footprints_not_a_double_count() -> None:
    # two UAVs flying the same lane side by side 500 m apart: most cells are shared
    pr = _problem([(10000.0, 10000.0), (10000.0, 10500.0)], [0.0, 0.0])
    u = np.zeros((1, 10))
    ev = evaluate(pr, u)
    assert ev.reward[0] == pytest.approx(_union_brute_force(pr, u)[0])
    single = evaluate(
        replace(
            pr,
            pos_ne_m=pr.pos_ne_m[:1],
            heading_rad=pr.heading_rad[:1],
            speed_m_s=pr.speed_m_s[:1],
            step_m=pr.step_m[:1],
            terminal=pr.terminal[:1],
        ),
        np.zeros((1, 5)),
    )
    # the second UAV adds one column (500 m) of new cells, not a whole second swath
    assert ev.reward[0] < 1.5 * single.reward[0]
    rng = np.random.default_rng(0)
    u = rng.uniform(-1, 1, (16, 10))
    ev = evaluate(pr, u)
    assert ev.reward == pytest.approx(_union_brute_force(pr, u))
    assert ev.j_uav.sum(axis=1) == pytest.approx(ev.j)


@pytest.mark.parametrize(
    "pos",
    [
        # a chain of three (one group: owner-table union)
        [(10000.0, 10000.0), (10000.0, 11000.0), (10000.0, 12000.0)],
        # two separate pairs at opposite corners (two groups: the pair path twice)
        [(2000.0, 2000.0), (2000.0, 3000.0), (28000.0, 28000.0), (28000.0, 27000.0)],
        # one pair and a loner far away
        [(5000.0, 5000.0), (5500.0, 5000.0), (25000.0, 25000.0)],
    ],
)
def test_reward_is_the_union_for_every_grouping_of_uavs(pos: list[tuple[float, float]]) -> None:
    pr = _problem(pos, [0.0] * len(pos))
    value = np.random.default_rng(3).random(AREA.n_cells)
    pr = replace(pr, cell_value=value)
    u = np.random.default_rng(4).uniform(-1, 1, (12, 5 * len(pos)))
    ev = evaluate(pr, u)
    assert ev.reward == pytest.approx(_union_brute_force(pr, u))
    assert ev.j_uav.sum(axis=1) == pytest.approx(ev.j)


def test_one_uav_reward_is_its_footprint_union_straight_or_turning() -> None:
    # the delta stencil's padding and a turning track's re-entered cells count once
    pr = _problem([(10100.0, 10300.0)], [0.3])
    u = np.concatenate(
        [np.zeros((1, 5)), np.ones((1, 5)), np.random.default_rng(5).uniform(-1, 1, (8, 5))]
    )
    ev = evaluate(pr, u)
    assert ev.reward == pytest.approx(_union_brute_force(pr, u))
    assert ev.j_uav[:, 0] == pytest.approx(ev.j)


def test_jc1_scores_every_track_point_not_only_the_end() -> None:
    hormone = np.zeros(AREA.n_cells)
    start = (5250.0, 5250.0)  # vertex (10.5 -> 11, 11)
    pr = _problem([start], [0.0], value=np.zeros(AREA.n_cells), hormone=hormone, w3=1.0)
    hv = np.linspace(0.0, 1.0, AREA.n_cells)
    pr = replace(pr, hormone=hv)
    u = np.zeros((1, 5))
    ev = evaluate(pr, u)
    tr = candidate_tracks(pr, u)
    vi = np.floor(tr.points_ne_m[0, 0] / 500.0 + 0.5).astype(int)
    vj = np.floor(tr.points_ne_m[0, 0, :, 1] / 500.0 + 0.5).astype(int)
    h_now = hv[11 * 60 + 11]
    want = sum(h_now - hv[i * 60 + j] for i, j in zip(vi[:, 0], vj, strict=True))
    assert ev.jc1[0] == pytest.approx(want)


def test_jc2_penalizes_close_same_heading_pairs_only() -> None:
    def jc2(heading_b: float, east_b: float) -> float:
        pr = _problem([(10000.0, 10000.0), (10000.0, east_b)], [0.0, heading_b], w3=1.0)
        return float(evaluate(pr, np.zeros((1, 10))).jc2[0])

    d = 1000.0
    # same heading, parallel: d constant at every point; f_o = exp(-r0 d / D) per point
    assert jc2(0.0, 10000.0 + d) == pytest.approx(-5 * math.exp(-d / 2000.0))
    assert jc2(0.0, 10000.0 + 4 * d) > jc2(0.0, 10000.0 + d)  # farther: smaller penalty
    # opposite headings: no track overlap to penalize
    assert jc2(math.pi, 10000.0 + d) == pytest.approx(0.0, abs=1e-12)


def test_plans_never_enter_a_forbidden_zone() -> None:
    # heading straight at the zone from 6 km: must turn away in time
    sc = SearchConfig(prior_p=1e-3)
    ctrl = SearchController(sc, AREA, [ZONE], SensorConfig(), load_scenario("search").uav, 5)
    state = {1: UavSearchState((8000.0, 15000.0), 0.0, 100.0)}
    t = 0.0
    pos = np.array(state[1].pos_ne_m)
    psi = 0.0
    for _ in range(30):
        plan = ctrl.decide(t, {1: UavSearchState((pos[0], pos[1]), psi, 100.0)})[1]
        # fly the whole plan (and its loiter) densely: never inside the zone
        ts = t + np.arange(0.0, plan.horizon * plan.step_s + 120.0, 1.0)
        pts = np.array([plan.pose_at(x)[0] for x in ts])
        assert not ZONE.contains(pts).any()
        pos, psi = plan.pose_at(t + plan.step_s)
        t += plan.step_s


def test_violations_count_forbidden_samples_and_trapped_end_poses() -> None:
    pr = _problem([(8000.0, 15000.0)], [0.0], threats=[ZONE])
    straight = np.zeros((1, 5))
    assert evaluate(pr, straight).violations[0] > 0
    assert violations(pr, candidate_tracks(pr, straight))[0] == evaluate(pr, straight).violations[0]
    turn = np.full((1, 5), 1.0)
    assert evaluate(pr, turn).violations[0] == 0


def test_de_turns_toward_a_valuable_region() -> None:
    value = np.zeros(AREA.n_cells)
    centers = AREA.cell_centers_ne_m()
    right = (centers[:, 1] > 16000.0) & (np.abs(centers[:, 0] - 12000.0) < 3000.0)
    value[right] = 1.0
    pr = _problem([(10000.0, 10000.0)], [0.0], value=value)
    res = DeRhcPlanner(SearchConfig().de, np.random.default_rng(0)).plan(pr)
    assert res.u[0, 0] > 0.5  # compass heading increases: a right turn toward the east
    assert res.evaluation.reward[0] > 0.0


VARIANTS = [
    ["search.planner=de-guided"],
    ["search.planner=de-rhc"],
    ["search.planner=greedy"],
    ["search.planner=random"],
    ["search.planner=lawnmower"],
    # every option of the DE planners, one at a time against each preset
    ["search.planner=de-guided", "search.guidance=value"],
    ["search.planner=de-guided", "search.guidance=none"],
    ["search.planner=de-guided", "search.optimizer=none"],
    ["search.planner=de-guided", "search.coverage_reward=false"],
    ["search.planner=de-guided", "search.footprint=per_uav"],
    ["search.planner=de-guided", "search.hormones=false"],
    ["search.planner=de-guided", "search.prior_model=bump"],
    ["search.planner=de-guided", "search.target_reward=p"],
    ["search.planner=de-rhc", "search.guidance=sweep"],
    ["search.planner=de-rhc", "search.coverage_reward=true"],
    ["search.planner=de-rhc", "search.footprint=per_uav"],
    ["search.planner=de-rhc", "search.hormones=false"],
    ["search.planner=de-rhc", "search.prior_model=bump"],
    ["search.planner=de-rhc", "search.target_reward=pd_p"],
    ["search.planner=greedy", "search.coverage_reward=false", "search.prior_model=bump"],
]


@pytest.mark.parametrize("sets", VARIANTS, ids=lambda v: ",".join(x.split(".", 1)[1] for x in v))
def test_every_planner_variant_is_deterministic_for_a_seed(sets: list[str]) -> None:
    sc = load_scenario("search", sets)
    assert sc.search is not None
    planner = sc.search.planner

    def run(seed: int) -> list[tuple[float, ...]]:
        w = sc.world
        assert w is not None and sc.search is not None
        ctrl = SearchController(sc.search, w.area, w.threats, w.sensor, sc.uav, seed)
        states = {
            k + 1: UavSearchState((s.pos_ned_m[0], s.pos_ned_m[1]), math.radians(s.heading_deg))
            for k, s in enumerate(sc.uav.spawn.states)  # type: ignore[union-attr]
        }
        out = []
        rng = np.random.default_rng(123)
        for k in range(4):
            for uid, st in states.items():
                cells = w.area.disc_cells(st.pos_ne_m, 1000.0)
                ctrl.ingest(uid, 20.0 * k, st.pos_ne_m, cells, rng.random(len(cells)) < 0.05)
            plans = ctrl.decide(20.0 * k, states)
            out.extend(plans[u].dpsi_rad for u in sorted(plans))
            states = {
                u: UavSearchState(
                    tuple(plans[u].pose_at(20.0 * (k + 1))[0]), plans[u].pose_at(20.0 * (k + 1))[1]
                )
                for u in plans
            }
        return out

    assert run(4) == run(4)
    if planner in ("de-guided", "de-rhc", "random") and sc.search.options().optimizer == "de":
        assert run(4) != run(5)


@pytest.mark.parametrize("seed", range(6))
def test_random_and_greedy_steps_stay_feasible_next_to_a_zone(seed: int) -> None:
    # 2.5 km south of the zone, heading north-east along it: only hard turns stay clear
    from gcs.swarm.search.baselines import GreedyPlanner, RandomPlanner

    pr = _problem([(11000.0, 7000.0)], [math.radians(10.0)], threats=[ZONE])
    for planner in (RandomPlanner(np.random.default_rng(seed)), GreedyPlanner()):
        res = planner.plan(pr)
        assert res.evaluation.violations[0] == 0


@pytest.mark.parametrize("seed", range(4))
def test_plan_reports_the_evaluation_of_the_plan_it_returns(seed: int) -> None:
    # guide and previous plan seed the per-UAV polish; whether it swaps rows or not, the
    # reported evaluation must be the returned plan's own
    rng = np.random.default_rng(seed)
    value = rng.random(AREA.n_cells)
    pr = _problem(
        [(8000.0, 8000.0), (9000.0, 12000.0), (20000.0, 25000.0)],
        [0.0, 0.5, 2.0],
        value=value,
        w3=0.1,
    )
    guide = rng.uniform(-1.0, 1.0, (3, 5))
    prev = rng.uniform(-1.0, 1.0, (3, 5))
    res = DeRhcPlanner(SearchConfig().de, np.random.default_rng(seed)).plan(pr, prev, guide)
    want = evaluate(pr, res.u.reshape(1, -1))
    assert res.evaluation.j == pytest.approx(want.j, rel=1e-12)
    assert res.evaluation.j_uav == pytest.approx(want.j_uav, rel=1e-12)
    assert res.evaluation.violations == pytest.approx(want.violations)


def test_polish_swaps_in_a_better_seed_row_and_reports_its_evaluation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a DE that returns "fly straight": the guide (turn right toward the value) must be swapped
    # in by the polish, and the evaluation reported must be that of the swapped plan
    import gcs.swarm.search.de_rhc as planner_mod
    from gcs.swarm.optim.de import DeResult

    value = np.zeros(AREA.n_cells)
    centers = AREA.cell_centers_ne_m()
    value[(centers[:, 1] > 11000.0) & (np.abs(centers[:, 0] - 12000.0) < 4000.0)] = 1.0
    pr = _problem([(10000.0, 10000.0)], [0.0], value=value)

    def straight(objective, lower, upper, n_blocks, rng, **kw):  # type: ignore[no-untyped-def]
        x = np.zeros(len(lower))
        return DeResult(x, float(objective(x[None]).sum()), x[None], np.zeros(1), 1, np.zeros(1))

    monkeypatch.setattr(planner_mod, "minimize_de_blocks", straight)
    guide = np.full((1, 5), 1.0)
    res = DeRhcPlanner(SearchConfig().de, np.random.default_rng(0)).plan(pr, None, guide)
    assert np.array_equal(res.u, guide)
    want = evaluate(pr, guide.reshape(1, -1))
    assert res.evaluation.j == pytest.approx(want.j, rel=1e-12)
    assert res.evaluation.j[0] > evaluate(pr, np.zeros((1, 5))).j[0]

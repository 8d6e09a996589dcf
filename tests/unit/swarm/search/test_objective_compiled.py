"""The compiled objective against the numpy reference: every term, violations, track points,
and the plans the DE makes with each (same seeds)."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from gcs.config.search import SearchConfig
from gcs.config.world import AreaConfig, ThreatZone
from gcs.swarm.search.de_rhc import DeRhcPlanner
from gcs.swarm.search.geometry import ForbiddenRaster, SwathStencil
from gcs.swarm.search.objective import (
    ObjectiveWeights,
    SearchProblem,
    UnionScratch,
    candidate_tracks,
    evaluate,
    penalized_per_uav,
    violations,
    violations_and_points,
)
from gcs.swarm.search.objective_compiled import evaluate_compiled, warm_up
from gcs.swarm.search.objective_numpy import evaluate_numpy

AREA = AreaConfig(cells_x=40, cells_y=50, cell_size_m=500.0)
ZONES = [
    ThreatZone(
        id="F",
        kind="no_fly",
        polygon_ne_m=[(8000.0, 6000.0), (8000.0, 12000.0), (12000.0, 12000.0), (12000.0, 6000.0)],
    ),
    ThreatZone(
        id="M",
        kind="no_fly",
        polygon_ne_m=[(14000.0, 18000.0), (18000.0, 22000.0), (14000.0, 24000.0)],
    ),
]


def random_problem(seed: int, n: int = 4, with_refs: bool = True) -> SearchProblem:
    """A random decision: UAVs anywhere (some outside the area), random layers and weights."""
    rng = np.random.default_rng(seed)
    size = np.array(AREA.size_ned_m)
    pos = rng.uniform(-3000.0, 1.0, (n, 2)) + rng.uniform(0.0, 1.0, (n, 2)) * (size + 3000.0)
    step = rng.uniform(800.0, 2000.0)
    weights = ObjectiveWeights(
        w3=rng.uniform(0.0, 0.5),
        w4=rng.uniform(0.0, 0.01),
        alpha_c=rng.uniform(0.5, 2.0),
        r0=rng.uniform(0.5, 2.0),
        turn_cost_s_per_rad=rng.uniform(0.0, 20.0),
        footprint_diameter_m=2000.0,
        w_track=rng.uniform(0.0, 1.0),
    )
    return SearchProblem(
        area=AREA,
        cell_value=rng.random(AREA.n_cells) * (rng.random(AREA.n_cells) < 0.7),
        hormone=rng.normal(0.0, 0.1, AREA.n_cells),
        terminal=rng.random((n, AREA.n_cells)),
        raster=ForbiddenRaster.build(AREA, ZONES, 1000.0, 300.0, 4000.0),
        swath=SwathStencil.build(1000.0, 500.0),
        pos_ne_m=pos,
        heading_rad=rng.uniform(-np.pi, np.pi, n),
        speed_m_s=np.full(n, 100.0),
        step_m=np.full(n, step),
        turn_radius_m=2000.0,
        horizon=5,
        samples_per_step=int(np.ceil(step / 500.0)),
        weights=weights,
        ref_ne_m=pos[:, None, :] + rng.normal(0.0, 3000.0, (n, 5, 2)) if with_refs else None,
        ref_weight=(rng.random(n) < 0.7).astype(float) if with_refs else None,
    )


def test_warm_up_compiles_once_and_later_calls_reuse_it() -> None:
    warm_up()
    pr = random_problem(0)
    evaluate_compiled(pr, np.zeros((2, 20)))
    from gcs.swarm.search.objective_compiled import _kernel

    assert len(_kernel.signatures) == 1  # every call has the warm-up's argument types


@pytest.mark.parametrize("seed", range(12))
def test_compiled_objective_equals_the_numpy_reference(seed: int) -> None:
    pr = random_problem(seed, n=1 + seed % 5, with_refs=seed % 3 != 0)
    n = pr.n_uav
    rng = np.random.default_rng(100 + seed)
    u = np.concatenate(
        [rng.uniform(-1.0, 1.0, (40, 5 * n)), np.ones((1, 5 * n)), np.zeros((1, 5 * n))]
    )
    a, b = evaluate_compiled(pr, u), evaluate_numpy(pr, u)
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert x.shape == y.shape, f.name
        if f.name.startswith("violations"):
            assert np.array_equal(x, y), f.name
        else:
            assert x == pytest.approx(y, rel=1e-10, abs=1e-9), f.name
    # the per-UAV penalized split sums to the total, as the DE's block selection assumes
    pen = penalized_per_uav(pr)(u)
    assert pen.sum(axis=1) == pytest.approx(b.penalized_cost(), rel=1e-10)


@pytest.mark.parametrize("seed", range(4))
def test_one_scratch_table_serves_many_batches(seed: int) -> None:
    # stamps carry over between calls: a reused table must give the same unions as a fresh one
    pr = random_problem(seed)
    rng = np.random.default_rng(seed)
    scratch = UnionScratch()
    for _ in range(5):
        u = rng.uniform(-1.0, 1.0, (int(rng.integers(1, 30)), 20))
        assert evaluate_compiled(pr, u, scratch).reward == pytest.approx(
            evaluate_compiled(pr, u).reward, rel=1e-12
        )


@pytest.mark.parametrize("seed", range(4))
def test_violations_and_points_match_the_geometry_module(seed: int) -> None:
    pr = random_problem(seed)
    u = np.random.default_rng(seed).uniform(-1.0, 1.0, (30, 20))
    tr = candidate_tracks(pr, u)
    for backend in ("compiled", "numpy"):
        viol, pts = violations_and_points(replace(pr, backend=backend), u)
        assert pts == pytest.approx(tr.points_ne_m, abs=1e-6)
        assert np.array_equal(viol, violations(pr, tr))


@pytest.mark.parametrize("seed", range(6))
def test_plans_are_identical_with_either_objective(seed: int) -> None:
    pr = random_problem(seed)
    rng = np.random.default_rng(seed)
    guide, prev = rng.uniform(-1.0, 1.0, (2, 4, 5))
    cfg = SearchConfig().de
    plans = {
        b: DeRhcPlanner(cfg, np.random.default_rng(seed)).plan(replace(pr, backend=b), prev, guide)
        for b in ("compiled", "numpy")
    }
    assert np.array_equal(plans["compiled"].u, plans["numpy"].u)
    assert plans["compiled"].evaluation.j == pytest.approx(plans["numpy"].evaluation.j, rel=1e-10)


def test_bad_candidate_width_names_the_field() -> None:
    with pytest.raises(ValueError, match="u: expected 20 columns"):
        evaluate(random_problem(0), np.zeros((3, 19)))

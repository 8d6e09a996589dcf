"""Factors (named override sets), baselines and paired pairs, engine options, --only, and the
definition checks that name the field and the value."""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.config import ScenarioError
from gcs.experiments.cli_options import with_cli_options
from gcs.experiments.plan import baseline_pairs, expand_grid, plan_sweep
from gcs.experiments.spec import ExperimentSpec, Level, spec_from_dict
from gcs.experiments.sweep import resolve_spec

LOSS = [
    Level(name="0%", set={"network.loss": 0.0}),
    Level(name="30%", set={"network.loss": 0.3}),
]


def _spec(**kw: object) -> ExperimentSpec:
    return spec_from_dict({"name": "t", "scenario": "heterogeneous", **kw})


def test_factors_cross_each_other_and_the_varied_keys_factors_first() -> None:
    grid = expand_grid({"flocking.delay_compensation": [True, False]}, {"loss": LOSS})
    assert [c.label for c in grid] == [
        "loss=0% delay_compensation=true",
        "loss=0% delay_compensation=false",
        "loss=30% delay_compensation=true",
        "loss=30% delay_compensation=false",
    ]
    assert grid[2].as_dict() == {"network.loss": 0.3, "flocking.delay_compensation": True}
    assert grid[2].overrides() == ["network.loss=0.3", "flocking.delay_compensation=true"]
    assert grid[3].level("loss") == "30%"


def test_baseline_pairs_match_every_other_axis() -> None:
    spec = _spec(
        factors={"loss": [lv.model_dump() for lv in LOSS]},
        vary={"flocking.delay_compensation": [True, False]},
        baseline={"flocking.delay_compensation": True},
    )
    configs = expand_grid(spec.vary, spec.factors)
    # compensation off is compared with compensation on at the same loss
    assert baseline_pairs(spec, configs) == [(1, 0), (3, 2)]
    both = spec.model_copy(update={"baseline": {"loss": "0%", "flocking.delay_compensation": True}})
    assert baseline_pairs(both, configs) == [(1, 0), (2, 0), (3, 0)]


def test_definition_errors_name_field_and_value() -> None:
    with pytest.raises(ScenarioError, match=r"baseline.*no such level"):
        _spec(factors={"loss": [lv.model_dump() for lv in LOSS]}, baseline={"loss": "5%"})
    with pytest.raises(ScenarioError, match="not a varied value"):
        _spec(vary={"network.delay_s": [0.0, 1.0]}, baseline={"network.delay_s": 2.0})
    with pytest.raises(ScenarioError, match="also set by"):
        _spec(factors={"loss": [lv.model_dump() for lv in LOSS]}, vary={"network.loss": [0.1]})
    with pytest.raises(ScenarioError, match="duplicate level"):
        _spec(factors={"loss": [LOSS[0].model_dump(), LOSS[0].model_dump()]})
    with pytest.raises(ScenarioError, match="seeds = 'base'"):
        _spec(seed=3, seeds="evaluation")
    with pytest.raises(ScenarioError, match="unknown engine option"):
        _spec(vary={"engine.speed": [1, 2]})
    with pytest.raises(ScenarioError, match="expected one of 3dof, kinematic"):
        _spec(vary={"engine.flight": ["3dof", "wobbly"]})
    with pytest.raises(ScenarioError, match="seeds"):
        _spec(seeds="validation")


def test_engine_options_reach_the_tasks_not_the_scenario() -> None:
    spec = spec_from_dict(
        {
            "name": "f",
            "scenario": "search",
            "vary": {"engine.flight": ["3dof", "kinematic"]},
            "overrides": {"duration_s": 60.0},
        }
    )
    plan = plan_sweep(with_cli_options(spec, runs=2))
    assert [t.flight for t in plan.tasks] == ["3dof", "3dof", "kinematic", "kinematic"]
    assert all("engine" not in o for t in plan.tasks for o in t.overrides)
    assert plan.tasks[0].scenario == plan.tasks[2].scenario


def test_tasks_carry_what_a_worker_needs(tmp_path: Path) -> None:
    spec = resolve_spec("delay_compensation", runs=3, duration_s=5.0)
    plan = plan_sweep(spec, out_dir=tmp_path)
    assert plan.split == "evaluation" and plan.seeds == [1_000_000, 1_000_001, 1_000_002]
    kept = [t for t in plan.tasks if t.keep]
    assert [t.run_index for t in kept] == [0] * len(plan.configurations)  # keep_results = first
    assert all(Path(t.out_dir).parent == tmp_path / "runs" for t in plan.tasks)
    assert plan.tasks[1].overrides[-1] == "seed=1000001"


def test_only_restricts_levels_and_drops_a_baseline_it_excludes() -> None:
    spec = resolve_spec("faults_mavlink", runs=2, only=["loss=0%,30%", "delay=0s"])
    plan = plan_sweep(spec)
    assert [c.label for c in plan.configurations] == ["loss=0% delay=0s", "loss=30% delay=0s"]
    assert baseline_pairs(spec, plan.configurations) == [(1, 0)]
    no_base = resolve_spec("faults_mavlink", runs=2, only=["delay=1s"])
    assert no_base.baseline == {}
    with pytest.raises(ScenarioError, match="no such level"):
        resolve_spec("faults_mavlink", only=["delay=7s"])
    with pytest.raises(ScenarioError, match="not a factor"):
        resolve_spec("faults_mavlink", only=["speed=1"])


def test_seed_options() -> None:
    assert resolve_spec("heterogeneous").seeds == "tuning"  # ad-hoc sweeps tune
    assert resolve_spec("heterogeneous", seeds="evaluation").seeds == "evaluation"
    base = resolve_spec("heterogeneous", seed=99)
    assert (base.seeds, base.seed) == ("base", 99)
    with pytest.raises(ScenarioError, match="base split"):
        resolve_spec("heterogeneous", seed=99, seeds="evaluation")
    with pytest.raises(ScenarioError, match="set by a factor"):
        resolve_spec("faults_mavlink", overrides=["network.tau_gc.loss=0.5"])

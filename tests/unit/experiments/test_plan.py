"""Experiment definitions and plans: grid expansion, seed derivation, --vary parsing, validation,
and the shipped definitions (they must plan against today's scenario models)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gcs.config import ScenarioError, load_scenario
from gcs.config.loader import available_scenarios, parse_override
from gcs.experiments.cli_options import parse_vary, split_top_level, with_cli_options
from gcs.experiments.plan import (
    baseline_pairs,
    derive_seed,
    derive_seeds,
    expand_grid,
    pending_key,
    plan_sweep,
)
from gcs.experiments.spec import (
    EXPERIMENT_DIR,
    available_experiments,
    load_experiment,
    spec_from_dict,
    toml_value,
)
from gcs.experiments.sweep import resolve_spec


def test_expand_grid_is_the_cartesian_product_first_axis_slowest() -> None:
    grid = expand_grid({"a": [1, 2], "b.c": ["x", "y", "z"]})
    assert [c.index for c in grid] == list(range(6))
    assert [c.as_dict() for c in grid] == [
        {"a": a, "b.c": b} for a in (1, 2) for b in ("x", "y", "z")
    ]
    assert grid[4].overrides() == ["a=2", 'b.c="y"']
    assert grid[4].label == "a=2 c=y"
    only = expand_grid({})
    assert len(only) == 1 and only[0].values == () and only[0].label == "baseline"


def test_labels_disambiguate_equal_leaves() -> None:
    (c,) = expand_grid({"network.tau_gc.delay_s": [1.0], "network.tau_cg.delay_s": [2.0]})
    assert c.label == "network.tau_gc.delay_s=1.0 network.tau_cg.delay_s=2.0"


def test_seeds_are_deterministic_distinct_and_prefix_stable() -> None:
    s20 = derive_seeds(1, 20)
    assert derive_seeds(1, 20) == s20
    assert derive_seeds(1, 5) == s20[:5]
    assert len(set(s20)) == 20
    assert all(0 <= s < 2**31 for s in s20)
    assert not set(derive_seeds(2, 20)) & set(s20)
    # the documented rule: SeedSequence(base, spawn_key=(i,)), first 32-bit word, 31 bits kept
    ss = np.random.SeedSequence(7, spawn_key=(3,))
    assert derive_seed(7, 3) == int(ss.generate_state(1, dtype=np.uint32)[0]) & 0x7FFFFFFF
    assert derive_seed(-1, 0) == derive_seed(2**64 - 1, 0)
    with pytest.raises(ValueError):
        derive_seeds(1, 0)


def test_parse_vary_reads_values_like_set() -> None:
    assert parse_vary("flocking.optimizer=gradient,pso,apf") == (
        "flocking.optimizer",
        ["gradient", "pso", "apf"],
    )
    assert parse_vary("network.delay_s=0,1.5,3") == ("network.delay_s", [0, 1.5, 3])
    assert parse_vary("flocking.delay_compensation=true,false")[1] == [True, False]
    assert parse_vary('a.b=[1, 2],[3,4],"x,y"')[1] == [[1, 2], [3, 4], "x,y"]
    assert split_top_level('1,{a = 1, b = 2},"q,\\"r"') == ["1", "{a = 1, b = 2}", '"q,\\"r"']


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("flocking.optimizer", "flocking.optimizer"),
        ("flocking.optimizer=", "flocking.optimizer"),
        ("flocking.optimizer=pso,,apf", "flocking.optimizer"),
        ("flocking.optimizer=pso,pso", "flocking.optimizer"),
        ("seed=1,2", "seed"),
        ("a..b=1,2", "a..b"),
    ],
)
def test_parse_vary_errors_name_the_key(text: str, field: str) -> None:
    with pytest.raises(ScenarioError) as err:
        parse_vary(text)
    assert err.value.source == "--vary" and err.value.field == field


@pytest.mark.parametrize(
    "value", [True, False, 0, -3, 2.5, 1e-9, "gradient", 'a "quoted" str', [1, 2.0], {"k": [1]}]
)
def test_toml_value_round_trips_through_set_parsing(value: object) -> None:
    assert parse_override(f"k={toml_value(value)}")[1] == value


def test_spec_validation_names_field_and_value() -> None:
    with pytest.raises(ScenarioError) as err:
        spec_from_dict({"name": "x", "scenario": "heterogeneous", "rnus": 3}, "def.toml")
    assert (err.value.source, err.value.field, err.value.reason) == (
        "def.toml",
        "rnus",
        "unknown field",
    )
    with pytest.raises(ScenarioError) as err:
        spec_from_dict({"name": "x", "scenario": "heterogeneous", "runs": 0})
    assert err.value.field == "runs" and err.value.value == 0
    with pytest.raises(ScenarioError, match="both varied and overridden"):
        spec_from_dict({"name": "x", "scenario": "s", "vary": {"a": [1, 2]}, "overrides": {"a": 3}})


def test_cli_options_apply_to_a_definition() -> None:
    base = spec_from_dict(
        {
            "name": "x",
            "scenario": "heterogeneous",
            "runs": 20,
            "vary": {"flocking.optimizer": ["gradient", "apf"]},
            "overrides": {"duration_s": 50.0},
        }
    )
    s = with_cli_options(
        base, runs=3, vary=[("network.delay_s", [0.0, 1.0])], overrides=["ugv.count=4"]
    )
    assert s.runs == 3
    assert s.vary == {"flocking.optimizer": ["gradient", "apf"], "network.delay_s": [0.0, 1.0]}
    assert s.override_strings() == ["duration_s=50.0", "ugv.count=4"]
    # a varied key replaces a fixed override of the same key ...
    s2 = with_cli_options(base, vary=[("duration_s", [10.0, 20.0])])
    assert "duration_s" not in s2.overrides and s2.vary["duration_s"] == [10.0, 20.0]
    # ... but fixing a varied key would silently pin the axis
    with pytest.raises(ScenarioError) as err:
        with_cli_options(base, overrides=["flocking.optimizer=pso"])
    assert (err.value.source, err.value.field, err.value.value) == (
        "--set",
        "flocking.optimizer",
        "pso",
    )
    assert "varied by this experiment" in err.value.reason


def test_plan_uses_the_same_seeds_in_every_configuration() -> None:
    spec = resolve_spec(
        "heterogeneous", runs=3, vary=["flocking.optimizer=gradient,apf"], duration_s=12.0
    )
    plan = plan_sweep(spec)
    assert plan.mission == "flocking" and plan.base_seed == load_scenario("heterogeneous").seed
    assert len(plan.tasks) == 6
    assert [t.seed for t in plan.tasks] == plan.seeds * 2
    assert [(t.config_index, t.run_index) for t in plan.tasks] == [
        (c, r) for c in range(2) for r in range(3)
    ]
    for t in plan.tasks:
        assert t.scenario.seed == t.seed
        assert t.scenario.duration_s == 12.0
        assert t.scenario.flocking is not None
        assert t.scenario.flocking.optimizer == ("gradient", "apf")[t.config_index]
    assert plan_sweep(resolve_spec("heterogeneous", runs=2, seed=99)).base_seed == 99


def test_plan_refuses_bad_values_before_running() -> None:
    with pytest.raises(ScenarioError) as err:
        plan_sweep(
            resolve_spec("heterogeneous", runs=1, vary=["flocking.optimizer=gradient,bogus"])
        )
    assert err.value.field == "flocking.optimizer" and err.value.value == "bogus"
    assert "optimizer=bogus" in err.value.source
    with pytest.raises(ScenarioError) as err:
        plan_sweep(resolve_spec("heterogeneous", runs=1, vary=["flocking.optimiser=pso,apf"]))
    assert err.value.reason == "unknown field"
    with pytest.raises(ScenarioError, match="metric"):
        plan_sweep(resolve_spec("heterogeneous", runs=1, metrics=["coverage_fraction"]))
    with pytest.raises(ScenarioError, match="no such scenario or experiment"):
        resolve_spec("no_such_thing")


def test_targets_resolve_to_scenarios_or_definitions(tmp_path: Path) -> None:
    assert resolve_spec("heterogeneous").scenario == "heterogeneous"
    assert resolve_spec("flocking_vs_apf").name == "flocking_vs_apf"
    assert resolve_spec(str(EXPERIMENT_DIR / "flocking_vs_apf.toml"), runs=4).runs == 4
    scen = tmp_path / "mine.toml"
    scen.write_text('name = "mine"\nmission = "none"\n', encoding="utf-8")
    assert resolve_spec(str(scen)).scenario == str(scen)
    with pytest.raises(ScenarioError, match="flocking or search"):
        plan_sweep(resolve_spec(str(scen)))
    (tmp_path / "exp.toml").write_text(
        'name = "e"\nscenario = "mine.toml"\nruns = 2\n', encoding="utf-8"
    )
    spec = resolve_spec(str(tmp_path / "exp.toml"))
    assert Path(spec.scenario) == scen.resolve()  # relative to the definition file


def test_shipped_definitions_do_not_shadow_scenarios() -> None:
    assert available_experiments(), "no experiment definitions shipped"
    assert not set(available_experiments()) & set(available_scenarios())


@pytest.mark.parametrize("name", available_experiments())
def test_shipped_definition_validates_against_the_scenario_model(name: str) -> None:
    """Every key of every shipped definition exists in the scenario model, except the keys a
    definition declares pending (added by another branch): it must fail on exactly those, and
    once they exist this test fails until pending_keys is emptied."""
    spec = load_experiment(name)
    assert spec.name == name
    assert spec.runs >= 10, "n >= 10 per cell"
    if spec.engine == "direct":
        assert spec.runs >= 20, "direct-engine comparisons run >= 20 seeds per configuration"
    if spec.pending_keys:
        with pytest.raises(ScenarioError) as info:
            plan_sweep(spec)
        assert pending_key(spec, info.value.field) is not None, info.value
        assert "pending_keys" in info.value.reason
        return
    plan = plan_sweep(spec)
    assert len(plan.tasks) == spec.runs * len(plan.configurations)
    assert plan_sweep(resolve_spec(name, runs=2)).seeds == plan.seeds[:2]
    if spec.baseline:
        assert baseline_pairs(spec, plan.configurations), "a baseline with nothing to compare"


def test_flocking_comparison_covers_default_pso_and_apf() -> None:
    spec = load_experiment("flocking_vs_apf")
    default = load_scenario(spec.scenario).flocking
    assert default is not None
    values = {lv.set["flocking.optimizer"] for lv in spec.factors["controller"]}
    assert {default.optimizer, "pso", "apf"} <= values
    assert spec.baseline == {"controller": "rhc-gradient"}


def test_flocking_definitions_randomize_the_uav_starts() -> None:
    for name in available_experiments():
        spec = load_experiment(name)
        if spec.scenario == "heterogeneous":
            assert spec.overrides.get("uav.randomize.paper_seed") == 0, name


def test_delay_definition_spans_zero_to_three_periods() -> None:
    spec = load_experiment("delay_compensation")
    period = load_scenario(spec.scenario).flocking.period_s  # type: ignore[union-attr]
    assert sorted(spec.vary["network.delay_s"]) == [k * period for k in range(4)]
    assert sorted(spec.vary["flocking.delay_compensation"]) == [False, True]


def test_faults_definition_is_a_mavlink_loss_by_delay_grid_with_asymmetric_random_delays() -> None:
    spec = load_experiment("faults_mavlink")
    assert spec.engine == "mavlink" and spec.runs >= 10 and spec.workers == 1
    plan = plan_sweep(resolve_spec("faults_mavlink", runs=1))
    assert len(plan.configurations) == len(spec.factors["loss"]) * len(spec.factors["delay"])
    nets = [t.scenario.network for t in plan.tasks]
    assert any(n.tau_cg.delay_mode == "random" for n in nets)  # type: ignore[union-attr]
    assert any(
        n.tau_gc.delay_s != n.tau_cg.delay_s
        for n in nets  # type: ignore[union-attr]
    ), "an asymmetric pattern (different per direction)"
    assert {n.tau_ac.loss for n in nets} >= {0.0, 0.3}  # type: ignore[union-attr]
    # every run's fleet process gets the same scenario: file + overrides (seed included)
    t = plan.tasks[-1]
    assert load_scenario(t.source, list(t.overrides)) == t.scenario


def test_search_definitions_cover_every_planner() -> None:
    for name in ("search_planners", "search_planners_random", "search_uniform_prior"):
        spec = load_experiment(name)
        planners = {lv.set["search.planner"] for lv in spec.factors["planner"]}
        assert planners == {"de-guided", "de-rhc", "lawnmower", "greedy", "random"}
        assert spec.flight == "3dof"


@pytest.mark.parametrize("name", ["search_planners_random", "search_uniform_prior"])
def test_search_definitions_draw_a_new_world_per_seed_shared_by_every_planner(name: str) -> None:
    plan = plan_sweep(resolve_spec(name, runs=3, duration_s=60.0))
    worlds: dict[int, list[tuple[float, float]]] = {}
    for t in plan.tasks:
        assert t.scenario.world is not None and t.scenario.search is not None
        targets = [tg.pos_ne_m for tg in t.scenario.world.targets]
        # common random numbers: every planner searches the same world for a seed
        assert worlds.setdefault(t.seed, targets) == targets
        informative = name == "search_planners_random"
        assert len(t.scenario.search.prior) == (5 if informative else 0)
        # the same world the simulator and the control center get from the file + seed
        again = load_scenario("search", list(t.overrides))
        assert again.world is not None
        assert [tg.pos_ne_m for tg in again.world.targets] == targets
    assert len({tuple(v) for v in worlds.values()}) == 3
    paper = [tg.pos_ne_m for tg in load_scenario("search").world.targets]  # type: ignore[union-attr]
    assert all(v != paper for v in worlds.values())


def test_paper_search_definition_keeps_table_6_2_targets() -> None:
    plan = plan_sweep(resolve_spec("search_planners", runs=2, duration_s=60.0))
    paper = load_scenario("search").world
    assert paper is not None
    for t in plan.tasks:
        assert t.scenario.world is not None
        assert t.scenario.world.targets == paper.targets


def test_toml_dotted_keys_quoted_or_not_mean_the_same(tmp_path: Path) -> None:
    quoted = tmp_path / "quoted.toml"
    quoted.write_text(
        'name = "q"\nscenario = "heterogeneous"\n[vary]\n"network.delay_s" = [0.0, 1.0]\n'
        '[overrides]\n"flocking.leader.speed_m_s" = 20.0\n',
        encoding="utf-8",
    )
    bare = tmp_path / "bare.toml"
    bare.write_text(
        'name = "q"\nscenario = "heterogeneous"\n[vary]\nnetwork.delay_s = [0.0, 1.0]\n'
        "[overrides]\nflocking.leader = { speed_m_s = 20.0 }\n",
        encoding="utf-8",
    )
    a, b = load_experiment(quoted), load_experiment(bare)
    assert a == b
    assert a.override_strings() == ["flocking.leader.speed_m_s=20.0"]
    # merged, not replaced: the leader keeps its start point and legs
    task = plan_sweep(a).tasks[0]
    assert task.scenario.flocking is not None
    assert task.scenario.flocking.leader.speed_m_s == 20.0
    assert task.scenario.flocking.leader.start_ned_m == (1020.0, 1020.0)

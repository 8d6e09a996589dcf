"""Search planner names and options: presets, composition, validation naming the field."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from gcs.config import load_scenario
from gcs.config.loader import ScenarioError
from gcs.config.search import PRESETS, PlannerOptions, SearchConfig


def test_de_rhc_is_the_chapters_method_and_de_guided_our_additions() -> None:
    assert SearchConfig(planner="de-rhc").options() == PlannerOptions(
        guidance="none",
        optimizer="de",
        coverage_reward=False,
        footprint="union",
        hormones=True,
        prior_model="particles",
        target_reward="p",
    )
    g = SearchConfig(planner="de-guided").options()
    assert (g.guidance, g.coverage_reward, g.target_reward) == ("sweep", True, "pd_p")
    assert set(PRESETS) == {"de-guided", "de-rhc", "lawnmower", "greedy", "random"}


def test_options_compose_over_the_preset() -> None:
    opts = SearchConfig(planner="de-rhc", guidance="sweep", hormones=False).options()
    assert opts.guidance == "sweep" and not opts.hormones
    assert not opts.coverage_reward  # the rest stays de-rhc's
    # a copy with another planner resolves afresh (no stale preset values)
    cfg = SearchConfig(planner="de-guided", footprint="per_uav")
    other = cfg.model_copy(update={"planner": "de-rhc"}).options()
    assert other.footprint == "per_uav" and other.guidance == "none"


def test_every_option_is_settable_from_the_command_line() -> None:
    sets = [
        "search.planner=de-rhc",
        "search.guidance=value",
        "search.optimizer=none",
        "search.coverage_reward=true",
        "search.footprint=per_uav",
        "search.hormones=false",
        "search.prior_model=bump",
        "search.target_reward=pd_p",
    ]
    sc = load_scenario("search", sets)
    assert sc.search is not None
    assert sc.search.options() == PlannerOptions(
        "value", "none", True, "per_uav", False, "bump", "pd_p"
    )


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ("search.planner=de", "search.planner"),
        ("search.guidance=lawn", "search.guidance"),
        ("search.optimizer=pso", "search.optimizer"),
        ("search.coverage_reward=maybe", "search.coverage_reward"),
        ("search.footprint=intersection", "search.footprint"),
        ("search.hormones=2", "search.hormones"),
        ("search.prior_model=gaussian", "search.prior_model"),
        ("search.target_reward=q", "search.target_reward"),
    ],
)
def test_a_bad_option_value_is_rejected_naming_the_field(override: str, field: str) -> None:
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        load_scenario("search", [override])


def test_inconsistent_options_are_rejected_naming_the_field() -> None:
    with pytest.raises(ValidationError, match=r"search\.optimizer: 'none' flies the guidance"):
        SearchConfig(planner="de-rhc", optimizer="none")
    with pytest.raises(ValidationError, match=r"search\.guidance: 'sweep' applies to the DE"):
        SearchConfig(planner="lawnmower", guidance="sweep")
    with pytest.raises(ValidationError, match=r"search\.optimizer: 'de' applies to the DE"):
        SearchConfig(planner="greedy", optimizer="de")
    # a copy that skips validation still cannot resolve to an inconsistent planner
    cfg = SearchConfig(planner="de-guided", optimizer="none")
    with pytest.raises(ValueError, match=r"search\.optimizer"):
        cfg.model_copy(update={"guidance": "none"}).options()

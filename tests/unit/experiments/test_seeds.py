"""The seed split: tuning and evaluation seeds never meet, and every shipped definition that a
README number comes from runs on evaluation seeds."""

from __future__ import annotations

import pytest

from gcs.config import load_scenario
from gcs.config.loader import available_scenarios
from gcs.experiments.seeds import (
    EVALUATION_SIZE,
    EVALUATION_START,
    TUNING_SIZE,
    TUNING_START,
    derive_seed,
    split_of,
    split_range,
    split_seeds,
)
from gcs.experiments.spec import available_experiments, load_experiment


def test_tuning_and_evaluation_ranges_are_disjoint() -> None:
    t0, t1 = split_range("tuning")
    e0, e1 = split_range("evaluation")
    assert (t0, t1) == (TUNING_START, TUNING_START + TUNING_SIZE)
    assert (e0, e1) == (EVALUATION_START, EVALUATION_START + EVALUATION_SIZE)
    assert t1 <= e0 or e1 <= t0
    tune = set(split_seeds("tuning", TUNING_SIZE))
    evaluate = set(split_seeds("evaluation", 5000))
    assert not tune & evaluate
    assert all(split_of(s) == "tuning" for s in tune)
    assert all(split_of(s) == "evaluation" for s in evaluate)


def test_split_seeds_are_prefix_stable_and_bounded() -> None:
    assert split_seeds("evaluation", 20)[:5] == split_seeds("evaluation", 5)
    assert split_seeds("evaluation", 3) == [1_000_000, 1_000_001, 1_000_002]
    with pytest.raises(ValueError, match="has 9000 seeds"):
        split_seeds("tuning", TUNING_SIZE + 1)
    with pytest.raises(ValueError, match="runs must be >= 1"):
        split_seeds("evaluation", 0)


def test_seeds_used_for_tuning_so_far_are_outside_the_evaluation_range() -> None:
    # bench scripts tune on small seeds (0-999) and the pre-split sweeps derived seeds from the
    # scenarios' base seeds: none of them is an evaluation seed
    assert all(split_of(s) != "evaluation" for s in range(1000))
    bases = {load_scenario(n).seed for n in available_scenarios()} | set(range(20))
    for base in bases:
        derived = split_seeds("base", 1000, base)
        assert all(split_of(s) != "evaluation" for s in derived), base
        assert derived[0] == derive_seed(base, 0)


def test_every_shipped_definition_reports_on_evaluation_seeds() -> None:
    names = available_experiments()
    assert names
    for name in names:
        spec = load_experiment(name)
        assert spec.seeds == "evaluation", f"{name}: seeds = {spec.seeds!r}"
        assert spec.seed is None, f"{name}: a base seed would bypass the split"

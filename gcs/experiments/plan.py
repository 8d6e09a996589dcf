"""A sweep's plan: configurations (the grid of varied values), seeds, and one task per run.

Every configuration runs the same seeds (common random numbers: spawn positions, delays and
optimizer streams match across configurations, so differences come from the configuration).
Seed i of a base seed is drawn from numpy's SeedSequence(base, spawn_key=(i,)): deterministic,
independent streams, and prefix-stable (the first 5 seeds of --runs 20 are those of --runs 5).
Each configuration's scenario is validated here, before any worker starts, so a bad value is
one clear error, not a sweep of failed runs.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gcs.config import Scenario, ScenarioError, load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.config.randomize import apply_randomization
from gcs.experiments.metrics import HEADLINE_METRICS, check_metrics
from gcs.experiments.spec import ExperimentSpec, format_value, toml_value

SEED_MASK = 0x7FFFFFFF  # seeds stay positive 31-bit integers: valid everywhere a seed goes
RUNNABLE_MISSIONS = ("flocking", "search")


@dataclass(frozen=True)
class Configuration:
    """One point of the grid: (key, value) per varied axis, in axis order."""

    index: int
    values: tuple[tuple[str, Any], ...]

    @property
    def label(self) -> str:
        """Short human label: last key component = value (the scenario itself when empty)."""
        if not self.values:
            return "baseline"
        leaves = [k.rsplit(".", 1)[-1] for k, _ in self.values]
        names = [
            leaf if leaves.count(leaf) == 1 else key
            for leaf, (key, _) in zip(leaves, self.values, strict=True)
        ]
        return " ".join(
            f"{n}={format_value(v)}" for n, (_, v) in zip(names, self.values, strict=True)
        )

    def overrides(self) -> list[str]:
        """The configuration as `--set` strings."""
        return [f"{k}={toml_value(v)}" for k, v in self.values]

    def as_dict(self) -> dict[str, Any]:
        """{dotted key: value}."""
        return dict(self.values)


def expand_grid(vary: Mapping[str, Sequence[Any]]) -> list[Configuration]:
    """Cartesian product of the axes, the first axis varying slowest (one empty config when
    nothing varies)."""
    keys = list(vary)
    combos = itertools.product(*(list(vary[k]) for k in keys))
    return [
        Configuration(i, tuple(zip(keys, combo, strict=True))) for i, combo in enumerate(combos)
    ]


def derive_seed(base_seed: int, index: int) -> int:
    """The index-th run seed of a base seed (see the module docstring)."""
    if index < 0:
        raise ValueError(f"run index must be >= 0, got {index}")
    ss = np.random.SeedSequence(int(base_seed) % 2**64, spawn_key=(int(index),))
    return int(ss.generate_state(1, dtype=np.uint32)[0]) & SEED_MASK


def derive_seeds(base_seed: int, runs: int) -> list[int]:
    """The first `runs` seeds of a base seed."""
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    return [derive_seed(base_seed, i) for i in range(runs)]


@dataclass(frozen=True)
class RunTask:
    """One run, self-contained so it can travel to any worker (no file access needed there)."""

    config_index: int
    run_index: int
    seed: int
    scenario: Scenario


@dataclass(frozen=True)
class SweepPlan:
    """Everything a sweep will do, decided before it starts."""

    spec: ExperimentSpec
    scenario_path: Path
    mission: str
    base_seed: int
    seeds: list[int]
    configurations: list[Configuration]
    tasks: list[RunTask]
    metrics: list[str]


def plan_sweep(spec: ExperimentSpec, scenario_dir: Path | None = None) -> SweepPlan:
    """Validate every configuration's scenario and list the runs (configuration-major)."""
    path = resolve_scenario_path(spec.scenario, scenario_dir)
    fixed = spec.override_strings()
    base = load_scenario(path, fixed)
    if base.mission not in RUNNABLE_MISSIONS:
        raise ScenarioError(
            str(path), "mission", base.mission, "the direct engine runs flocking or search missions"
        )
    base_seed = base.seed if spec.seed is None else spec.seed
    seeds = derive_seeds(base_seed, spec.runs)
    configs = expand_grid(spec.vary)
    tasks: list[RunTask] = []
    for config in configs:
        try:
            scenario = load_scenario(path, fixed + config.overrides())
        except ScenarioError as exc:
            raise ScenarioError(
                f"{exc.source} [{config.label}]", exc.field, exc.value, exc.reason
            ) from None
        if scenario.mission not in RUNNABLE_MISSIONS:
            raise ScenarioError(
                f"{path} [{config.label}]",
                "mission",
                scenario.mission,
                "the direct engine runs flocking or search missions",
            )
        for i, seed in enumerate(seeds):
            run_scenario = apply_randomization(scenario.model_copy(update={"seed": seed}))
            tasks.append(RunTask(config.index, i, seed, run_scenario))
    metrics = list(spec.metrics) or list(HEADLINE_METRICS[base.mission])
    try:
        check_metrics(metrics, base.mission)
    except ValueError as exc:
        raise ScenarioError(spec.name, "metrics", metrics, str(exc)) from None
    return SweepPlan(spec, path, base.mission, base_seed, seeds, configs, tasks, metrics)

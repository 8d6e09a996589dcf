"""A sweep's plan: configurations (the grid of factors and varied values), seeds, one task per run.

Every configuration runs the same seeds (common random numbers: spawn positions, worlds, delays
and optimizer streams match across configurations, so differences come from the
configuration). Seeds come from the definition's split (gcs.experiments.seeds: tuning,
evaluation, or derived from a base seed). Each configuration's scenario is validated here,
before any worker starts, so a bad value is one clear error, not a sweep of failed runs.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.config import Scenario, ScenarioError, load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.config.randomize import apply_randomization
from gcs.experiments.metrics import HEADLINE_METRICS, check_metrics
from gcs.experiments.seeds import SEED_MASK, derive_seed, split_seeds
from gcs.experiments.spec import ENGINE_KEYS, ExperimentSpec, Level, format_value, toml_value

__all__ = ["SEED_MASK", "derive_seed", "derive_seeds"]
RUNNABLE_MISSIONS = ("flocking", "search")


@dataclass(frozen=True)
class Configuration:
    """One point of the grid: a level per axis, and every dotted key those levels set."""

    index: int
    values: tuple[tuple[str, Any], ...]
    levels: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        if not self.levels and self.values:  # a plain vary grid: one key per axis
            object.__setattr__(self, "levels", tuple((k, format_value(v)) for k, v in self.values))

    @property
    def label(self) -> str:
        """Short human label: axis (last key component when unambiguous) = level."""
        if not self.levels:
            return "baseline"
        leaves = [k.rsplit(".", 1)[-1] for k, _ in self.levels]
        names = [
            leaf if leaves.count(leaf) == 1 else key
            for leaf, (key, _) in zip(leaves, self.levels, strict=True)
        ]
        return " ".join(f"{n}={lv}" for n, (_, lv) in zip(names, self.levels, strict=True))

    def level(self, axis: str) -> str:
        """This configuration's level name on one axis."""
        return dict(self.levels)[axis]

    def overrides(self) -> list[str]:
        """The scenario keys of the configuration as `--set` strings (engine keys excluded)."""
        return [f"{k}={toml_value(v)}" for k, v in self.values if k not in ENGINE_KEYS]

    def engine_options(self) -> dict[str, Any]:
        """The engine keys of the configuration, without the `engine.` prefix."""
        return {k.split(".", 1)[1]: v for k, v in self.values if k in ENGINE_KEYS}

    def as_dict(self) -> dict[str, Any]:
        """{dotted key: value}."""
        return dict(self.values)


def expand_grid(
    vary: Mapping[str, Sequence[Any]], factors: Mapping[str, Sequence[Level]] | None = None
) -> list[Configuration]:
    """Cartesian product of the factors then the varied axes, the first axis varying slowest
    (one empty configuration when nothing varies)."""
    axes: list[list[tuple[str, str, tuple[tuple[str, Any], ...]]]] = []
    for name, levels in (factors or {}).items():
        axes.append([(name, lv.name, tuple(lv.set.items())) for lv in levels])
    for key, values in vary.items():
        axes.append([(key, format_value(v), ((key, v),)) for v in values])
    out: list[Configuration] = []
    for i, combo in enumerate(itertools.product(*axes)):
        values = tuple(kv for _, _, kvs in combo for kv in kvs)
        out.append(Configuration(i, values, tuple((a, lv) for a, lv, _ in combo)))
    return out


def derive_seeds(base_seed: int, runs: int) -> list[int]:
    """The first `runs` seeds derived from a base seed (the "base" split)."""
    return split_seeds("base", runs, base_seed)


@dataclass(frozen=True)
class RunTask:
    """One run, self-contained so it can travel to any worker (no file access needed there)."""

    config_index: int
    run_index: int
    seed: int
    scenario: Scenario
    engine: str = "direct"
    flight: str = "3dof"
    source: str = ""  # the scenario file (a MAVLink run's fleet process loads it too)
    overrides: tuple[str, ...] = ()  # every --set of this run, seed included
    keep: bool = False  # write results.json for this run
    out_dir: str = ""  # where a kept or MAVLink run writes its files
    snapshots_s: tuple[float, ...] = ()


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
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def split(self) -> str:
        """The seed split the runs come from."""
        return self.spec.seeds


def plan_sweep(
    spec: ExperimentSpec, scenario_dir: Path | None = None, out_dir: Path | None = None
) -> SweepPlan:
    """Validate every configuration's scenario and list the runs (configuration-major)."""
    path = resolve_scenario_path(spec.scenario, scenario_dir)
    fixed = spec.override_strings()
    try:
        return _plan(spec, path, fixed, out_dir)
    except ScenarioError as exc:
        pending = pending_key(spec, exc.field)
        if pending is None:
            raise
        reason = f"{exc.reason} ({pending} is in pending_keys: it runs once that key exists)"
        raise ScenarioError(exc.source, exc.field, exc.value, reason) from None


def pending_key(spec: ExperimentSpec, field_name: str) -> str | None:
    """The pending key a validation error is about, if any."""
    for key in spec.pending_keys:
        if (
            field_name == key
            or field_name.startswith(key + ".")
            or key.startswith(field_name + ".")
        ):
            return key
    return None


def _plan(spec: ExperimentSpec, path: Path, fixed: list[str], out_dir: Path | None) -> SweepPlan:
    base = load_scenario(path, fixed)
    if base.mission not in RUNNABLE_MISSIONS:
        raise ScenarioError(
            str(path), "mission", base.mission, "experiments run flocking or search missions"
        )
    base_seed = base.seed if spec.seed is None else spec.seed
    try:
        seeds = split_seeds(spec.seeds, spec.runs, base_seed)
    except ValueError as exc:
        raise ScenarioError(spec.name, "seeds", spec.seeds, str(exc)) from None
    configs = expand_grid(spec.vary, spec.factors)
    runs_dir = (out_dir or Path(".")) / "runs"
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
                "experiments run flocking or search missions",
            )
        flight = str(config.engine_options().get("flight", spec.flight))
        for i, seed in enumerate(seeds):
            run_scenario = apply_randomization(scenario.model_copy(update={"seed": seed}))
            keep = spec.keep_results == "all" or (spec.keep_results == "first" and i == 0)
            tasks.append(
                RunTask(
                    config.index,
                    i,
                    seed,
                    run_scenario,
                    engine=spec.engine,
                    flight=flight,
                    source=str(path),
                    overrides=(*fixed, *config.overrides(), f"seed={seed}"),
                    keep=keep,
                    out_dir=str(runs_dir / f"c{config.index:02d}-r{i:03d}"),
                    snapshots_s=tuple(spec.snapshots_s) if keep else (),
                )
            )
    metrics = list(spec.metrics) or list(HEADLINE_METRICS[base.mission])
    try:
        check_metrics(metrics, base.mission)
    except ValueError as exc:
        raise ScenarioError(spec.name, "metrics", metrics, str(exc)) from None
    return SweepPlan(spec, path, base.mission, base_seed, seeds, configs, tasks, metrics)


def baseline_pairs(spec: ExperimentSpec, configs: Sequence[Configuration]) -> list[tuple[int, int]]:
    """(configuration, its baseline) for every configuration that is not a baseline itself:
    the baseline partner has the definition's baseline levels and this configuration's
    levels on every other axis."""
    if not spec.baseline:
        return []
    want = {a: format_value(v) if a in spec.vary else str(v) for a, v in spec.baseline.items()}
    by_levels = {c.levels: c.index for c in configs}
    pairs: list[tuple[int, int]] = []
    for c in configs:
        partner = tuple((a, want.get(a, lv)) for a, lv in c.levels)
        b = by_levels.get(partner)
        if b is not None and b != c.index:
            pairs.append((c.index, b))
    return pairs

"""Experiment definitions: which scenario, which axes to vary, how many seeds, what to report.

A definition is a TOML file (config/experiments/NAME.toml) validated by `ExperimentSpec`
(extra="forbid", like every scenario model), or is built from the command line
(`swarmgcs experiment SCENARIO --runs N --vary key=v1,v2 --set key=value`). Values are typed
TOML values; they reach the scenario through the same dotted overrides as `swarmgcs run --set`,
so one validation path (gcs.config.loader) judges them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from gcs.config import ScenarioError
from gcs.config.loader import read_toml, resolve_scenario_path
from gcs.experiments.seeds import SeedSplit
from gcs.resources import experiment_dir as shipped_experiments

EXPERIMENT_DIR = shipped_experiments()
DEFAULT_RUNS = 20
# Keys under this prefix are options of the run engine, not scenario keys (vary or factor them
# like scenario keys: engine.flight = ["3dof", "kinematic"]).
ENGINE_KEYS = {"engine.flight": ("3dof", "kinematic")}


class Level(BaseModel):
    """One level of a factor: a name for tables and the overrides it applies together."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1)
    set: dict[str, Any] = {}

    @field_validator("set", mode="before")
    @classmethod
    def _dotted(cls, value: Any) -> Any:
        return _flatten_tables(value) if isinstance(value, Mapping) else value

    @field_validator("set")
    @classmethod
    def _keys(cls, values: dict[str, Any]) -> dict[str, Any]:
        for key, value in values.items():
            _check_key(key)
            _check_engine_value(key, value)
            toml_value(value)
        return values


class ExperimentSpec(BaseModel):
    """One Monte Carlo sweep: the cartesian product of `vary`, `runs` seeds each.

    - scenario: a scenario name (config/scenarios/NAME.toml) or a path (relative paths are
      looked up beside the definition file first).
    - runs: seeds per configuration, derived from `seed` (default: the scenario's seed).
    - vary: dotted scenario key -> list of values, in axis order (the first varies slowest).
    - overrides: dotted scenario key -> value, applied to every run before the varied keys.
      Keys may be quoted ("network.delay_s" = ...) or TOML dotted keys; a table value is
      merged key by key, never replacing the scenario's whole table.
    - metrics: headline summary keys for the Markdown table and the plots (a key with
      sub-keys, e.g. coverage_fraction, stands for all of them); empty = the mission's defaults.
    - seeds: which split the run seeds come from (gcs.experiments.seeds): "evaluation" for
      every number that is reported, "tuning" while choosing parameters, "base" = derived
      from `seed` (ad-hoc sweeps).
    - factors: name -> levels, each level a named set of overrides applied together (e.g. a
      delay pattern setting every link direction); crossed with each other and with `vary`
      (factors first, in order, then the vary axes).
    - baseline: axis -> level (a factor's level name, or a varied value): the configuration
      every other is compared with by paired differences on the same seeds; axes not named
      are matched (so with loss x delay and baseline {delay = "none"} each loss has its own).
    - engine: "direct" (lockstep, in the worker) or "mavlink" (fleet process + control center
      per run, one run per worker at a time); flight: how the direct search engine flies.
    - keep_results: which runs keep results.json (series, tracks) for the figures;
      snapshots_s: search-map snapshot times recorded in the kept runs (figure 6.16).
    - workers: the LocalCluster size this definition wants at most (a MAVLink run is three
      processes: on 2 cores one at a time); --workers overrides it.
    - pending_keys: scenario keys this definition uses that another branch is adding; until
      it merges the definition fails validation on exactly these (tests check that).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1)
    description: str = ""
    scenario: str = Field(min_length=1)
    runs: int = Field(DEFAULT_RUNS, ge=1, le=100000)
    seed: int | None = None
    seeds: SeedSplit = "tuning"
    vary: dict[str, list[Any]] = {}
    factors: dict[str, list[Level]] = {}
    baseline: dict[str, Any] = {}
    overrides: dict[str, Any] = {}
    metrics: list[str] = []
    engine: Literal["direct", "mavlink"] = "direct"
    flight: Literal["3dof", "kinematic"] = "3dof"
    keep_results: Literal["none", "first", "all"] = "first"
    snapshots_s: list[float] = []
    workers: int | None = Field(None, ge=1, le=1024)
    pending_keys: list[str] = []

    @field_validator("vary", "overrides", "baseline", mode="before")
    @classmethod
    def _dotted(cls, value: Any) -> Any:
        """TOML dotted keys (`flocking.optimizer = ...` unquoted) arrive as nested tables:
        turn them back into dotted keys so both spellings mean the same."""
        return _flatten_tables(value) if isinstance(value, Mapping) else value

    @field_validator("vary")
    @classmethod
    def _axes(cls, vary: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for key, values in vary.items():
            _check_key(key)
            if key == "seed":
                raise ValueError("'seed' cannot be varied: seeds are derived from the base seed")
            if not values:
                raise ValueError(f"vary.{key}: needs at least one value")
            for v in values:
                _check_engine_value(key, v)
            literals = [toml_value(v) for v in values]
            dup = sorted({v for v in literals if literals.count(v) > 1})
            if dup:
                raise ValueError(f"vary.{key}: duplicate value(s) {', '.join(dup)}")
        return vary

    @field_validator("overrides")
    @classmethod
    def _overrides(cls, overrides: dict[str, Any]) -> dict[str, Any]:
        for key, value in overrides.items():
            _check_key(key)
            if key in ENGINE_KEYS:
                raise ValueError(f"{key} is an engine option: set it with the definition's field")
            toml_value(value)
        return overrides

    @field_validator("factors")
    @classmethod
    def _factors(cls, factors: dict[str, list[Level]]) -> dict[str, list[Level]]:
        for name, levels in factors.items():
            if not levels:
                raise ValueError(f"factors.{name}: needs at least one level")
            names = [lv.name for lv in levels]
            dup = sorted({n for n in names if names.count(n) > 1})
            if dup:
                raise ValueError(f"factors.{name}: duplicate level name(s) {', '.join(dup)}")
        return factors

    @field_validator("metrics")
    @classmethod
    def _metrics(cls, metrics: list[str]) -> list[str]:
        for m in metrics:
            _check_key(m)
        return metrics

    @model_validator(mode="after")
    def _disjoint(self) -> ExperimentSpec:
        both = sorted(set(self.vary) & set(self.overrides))
        if both:
            raise ValueError(f"key(s) {', '.join(both)} both varied and overridden")
        clash = sorted(set(self.factors) & set(self.vary))
        if clash:
            raise ValueError(f"axis name(s) {', '.join(clash)} used by a factor and vary")
        set_by: dict[str, str] = {}
        for name, levels in self.factors.items():
            for key in {k for lv in levels for k in lv.set}:
                if key in self.vary or key in self.overrides or key in set_by:
                    other = set_by.get(key, "vary/overrides")
                    raise ValueError(f"factors.{name} sets {key}, also set by {other}")
                set_by[key] = f"factors.{name}"
        for axis, level in self.baseline.items():
            if axis in self.factors:
                if level not in [lv.name for lv in self.factors[axis]]:
                    raise ValueError(f"baseline.{axis} = {level!r}: no such level")
            elif axis in self.vary:
                if toml_value(level) not in [toml_value(v) for v in self.vary[axis]]:
                    raise ValueError(f"baseline.{axis} = {toml_value(level)}: not a varied value")
            else:
                raise ValueError(f"baseline.{axis}: not a factor or varied key")
        for key in self.pending_keys:
            _check_key(key)
        if self.seed is not None and self.seeds != "base":
            raise ValueError(
                f"seed = {self.seed} needs seeds = 'base' (the {self.seeds} split has fixed seeds)"
            )
        return self

    def axes(self) -> list[str]:
        """Grid axes in order: factors, then varied keys."""
        return [*self.factors, *self.vary]

    def override_strings(self) -> list[str]:
        """`overrides` as `--set` strings."""
        return [f"{k}={toml_value(v)}" for k, v in self.overrides.items()]


def _flatten_tables(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in table.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, Mapping):
            out.update(_flatten_tables(v, key))
        else:
            out[key] = v
    return out


def _check_key(key: str) -> None:
    parts = key.split(".")
    if not key or any(not p.strip() or p != p.strip() for p in parts):
        raise ValueError(f"{key!r} is not a dotted key (like flocking.optimizer)")
    if parts[0] == "engine" and key not in ENGINE_KEYS:
        raise ValueError(f"{key!r}: unknown engine option (known: {', '.join(ENGINE_KEYS)})")


def _check_engine_value(key: str, value: Any) -> None:
    if key in ENGINE_KEYS and value not in ENGINE_KEYS[key]:
        raise ValueError(f"{key} = {value!r}: expected one of {', '.join(ENGINE_KEYS[key])}")


def toml_value(value: Any) -> str:
    """A TOML literal for a value, so typed values can travel as `--set key=literal` strings."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return (
            "{"
            + ", ".join(f"{json.dumps(str(k))} = {toml_value(v)}" for k, v in value.items())
            + "}"
        )
    raise ValueError(f"{value!r} ({type(value).__name__}) is not a TOML value")


def format_value(value: Any) -> str:
    """How a configuration value reads in tables and labels (strings bare, the rest TOML)."""
    return value if isinstance(value, str) else toml_value(value)


def first_error(exc: ValidationError) -> str:
    err = exc.errors()[0]
    msg = str(err.get("msg", "invalid"))
    return msg.removeprefix("Value error, ")


def resolve_experiment_path(name_or_path: str | Path, experiment_dir: Path | None = None) -> Path:
    """A bare name maps to config/experiments/NAME.toml; anything else is a path."""
    return resolve_scenario_path(name_or_path, experiment_dir or EXPERIMENT_DIR)


def available_experiments(experiment_dir: Path | None = None) -> list[str]:
    """Names of the shipped experiment definitions."""
    return sorted(p.stem for p in (experiment_dir or EXPERIMENT_DIR).glob("*.toml"))


def is_experiment_file(path: Path) -> bool:
    """Whether a TOML file is an experiment definition (it names a scenario) or a scenario."""
    try:
        data = read_toml(path)
    except ScenarioError:
        return False
    return "scenario" in data and "mission" not in data


def spec_from_dict(data: Mapping[str, Any], source: str = "<experiment>") -> ExperimentSpec:
    """Validate a raw mapping; the first error becomes a ScenarioError naming field and value."""
    try:
        return ExperimentSpec.model_validate(dict(data))
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = err.get("loc", ())
        field = ".".join(str(p) for p in loc) or "<root>"
        value = None if err.get("type") == "missing" or not loc else err.get("input")
        reason = "unknown field" if err.get("type") == "extra_forbidden" else first_error(exc)
        raise ScenarioError(source, field, value, reason) from None


def load_experiment(name_or_path: str | Path, experiment_dir: Path | None = None) -> ExperimentSpec:
    """Read and validate an experiment definition; its scenario path is made absolute."""
    path = resolve_experiment_path(name_or_path, experiment_dir)
    source = str(path)
    if not path.is_file():
        known = ", ".join(available_experiments(experiment_dir)) or "none"
        raise ScenarioError(
            source, "<file>", str(name_or_path), f"no such experiment (known: {known})"
        )
    spec = spec_from_dict(read_toml(path, source), source)
    beside = path.parent / spec.scenario
    if ("/" in spec.scenario or spec.scenario.endswith(".toml")) and beside.is_file():
        spec = spec.model_copy(update={"scenario": str(beside.resolve())})
    return spec

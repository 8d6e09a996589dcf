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
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from gcs.config import ScenarioError
from gcs.config.loader import parse_override, read_toml, resolve_scenario_path
from gcs.resources import experiment_dir as shipped_experiments

EXPERIMENT_DIR = shipped_experiments()
DEFAULT_RUNS = 20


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
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1)
    description: str = ""
    scenario: str = Field(min_length=1)
    runs: int = Field(DEFAULT_RUNS, ge=1, le=100000)
    seed: int | None = None
    vary: dict[str, list[Any]] = {}
    overrides: dict[str, Any] = {}
    metrics: list[str] = []

    @field_validator("vary", "overrides", mode="before")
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
            toml_value(value)
        return overrides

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
        return self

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


def split_top_level(text: str) -> list[str]:
    """Split on commas outside brackets, braces and quotes: `1,[2,3],"a,b"` -> 3 items."""
    items: list[str] = []
    depth = 0
    quote: str | None = None
    start = 0
    escaped = False
    for i, ch in enumerate(text):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\" and quote == '"':
                escaped = True
            elif ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    items.append(text[start:])
    return items


def parse_vary(text: str) -> tuple[str, list[Any]]:
    """`dotted.key=v1,v2,...` -> (key, typed values); each value is read like a `--set` value
    (a TOML literal, else a bare string)."""
    if "=" not in text:
        raise ScenarioError("--vary", text, text, "expected dotted.key=v1,v2,...")
    key, raw = text.split("=", 1)
    key = key.strip()
    pieces = [p.strip() for p in split_top_level(raw)]
    if not raw.strip() or any(not p for p in pieces):
        raise ScenarioError("--vary", key, raw, "expected a comma-separated list of values")
    values = [parse_override(f"{key}={p}")[1] for p in pieces]
    try:
        ExperimentSpec(name="cli", scenario="cli", vary={key: values})
    except ValidationError as exc:
        raise ScenarioError("--vary", key, raw, _first_error(exc)) from None
    return key, values


def _first_error(exc: ValidationError) -> str:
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
        reason = "unknown field" if err.get("type") == "extra_forbidden" else _first_error(exc)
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


def with_cli_options(
    spec: ExperimentSpec,
    runs: int | None = None,
    vary: Sequence[tuple[str, list[Any]]] = (),
    overrides: Sequence[str] = (),
    metrics: Sequence[str] = (),
) -> ExperimentSpec:
    """The definition with command-line options applied: --runs replaces the run count,
    --vary adds an axis (replacing an axis or a fixed override of the same key), --set adds
    fixed overrides (setting a varied key is an error: it would silently pin the axis)."""
    new_vary = dict(spec.vary)
    new_overrides = dict(spec.overrides)
    for key, values in vary:
        new_vary[key] = values
        new_overrides.pop(key, None)
    for text in overrides:
        path, value = parse_override(text)
        key = ".".join(path)
        if key in new_vary:
            raise ScenarioError(
                "--set", key, value, f"varied by this experiment (change it with --vary {key}=...)"
            )
        new_overrides[key] = value
    data = spec.model_dump()
    data["vary"] = new_vary
    data["overrides"] = new_overrides
    if runs is not None:
        data["runs"] = runs
    if metrics:
        data["metrics"] = list(metrics)
    return spec_from_dict(data, "command line")

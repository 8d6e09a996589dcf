"""Load a scenario by name or path, apply `--set dotted.key=value` overrides, validate.

Every failure becomes one ScenarioError naming the file, the field and the offending value,
so the CLI can print one line and exit with code 2.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from gcs.config.randomize import apply_randomization
from gcs.config.scenario import Scenario
from gcs.resources import scenario_dir as shipped_scenarios

SCENARIO_DIR = shipped_scenarios()


class ScenarioError(Exception):
    """A scenario that cannot be used; the message is the one line shown to the user."""

    def __init__(self, source: str, field: str, value: object, reason: str) -> None:
        self.source = source
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{source}: field '{field}' = {value!r}: {reason}")


def resolve_scenario_path(name_or_path: str | Path, scenario_dir: Path | None = None) -> Path:
    """An existing file is that file; otherwise a bare name is a shipped definition
    (config/scenarios/NAME.toml), and anything path-like is a path. A folder named like a
    scenario in the current directory never shadows it."""
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.is_file():
        return candidate
    if candidate.suffix == ".toml" or "/" in text or "\\" in text:
        return candidate
    return (scenario_dir or SCENARIO_DIR) / f"{text}.toml"


def read_toml(path: Path, source: str | None = None) -> dict[str, Any]:
    """A TOML file as a dict; syntax and encoding errors become a ScenarioError naming it."""
    where = source or str(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(where, "<toml>", None, f"TOML syntax error: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(where, "<file>", None, f"not UTF-8 text: {exc}") from None
    except OSError as exc:
        raise ScenarioError(where, "<file>", None, f"cannot read: {exc.strerror}") from None


def available_scenarios(scenario_dir: Path | None = None) -> list[str]:
    """Names of the shipped scenarios."""
    return sorted(p.stem for p in (scenario_dir or SCENARIO_DIR).glob("*.toml"))


def parse_override(text: str) -> tuple[list[str], Any]:
    """`a.b.c=value` -> (['a','b','c'], value); value parsed as TOML, else kept as a string."""
    if "=" not in text:
        raise ScenarioError("--set", text, text, "expected dotted.key=value")
    key, raw = text.split("=", 1)
    path = [part for part in key.strip().split(".") if part]
    if not path:
        raise ScenarioError("--set", key, raw, "empty key")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """A deep copy of `data` with each override applied (intermediate tables created)."""
    out: dict[str, Any] = copy.deepcopy(dict(data))
    for text in overrides:
        path, value = parse_override(text)
        node = out
        for part in path[:-1]:
            nxt = node.get(part)
            if nxt is None:
                nxt = {}
                node[part] = nxt
            if not isinstance(nxt, dict):
                raise ScenarioError("--set", ".".join(path), value, f"'{part}' is not a table")
            node = nxt
        node[path[-1]] = value
    return out


def _lookup(data: Any, loc: tuple[Any, ...]) -> Any:
    node = data
    for part in loc:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def scenario_from_dict(data: Mapping[str, Any], source: str = "<scenario>") -> Scenario:
    """Validate a raw mapping (the first error becomes a ScenarioError); draw a random world."""
    try:
        scenario = Scenario.model_validate(dict(data))
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(p for p in err.get("loc", ()) if not (isinstance(p, str) and p in _TAGS))
        field = ".".join(str(p) for p in loc) or "<root>"
        value = err.get("input") if err.get("type") != "missing" else None
        if isinstance(value, Mapping):
            # a model-level check: the reason names the fields; the whole table is noise
            value = "{...}"
        reason = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        if err.get("type") == "extra_forbidden":
            reason = "unknown field"
        raise ScenarioError(source, field, value, reason) from None
    try:
        return apply_randomization(scenario)  # [world.randomize]: targets drawn from the seed
    except ValueError as exc:
        raise ScenarioError(source, "world.randomize", "{...}", str(exc)) from None


_TAGS = {"explicit", "random", "grid"}


def load_scenario(
    name_or_path: str | Path,
    overrides: Iterable[str] = (),
    scenario_dir: Path | None = None,
) -> Scenario:
    """Read, override and validate a scenario file."""
    path = resolve_scenario_path(name_or_path, scenario_dir)
    source = str(path)
    if not path.is_file():
        known = ", ".join(available_scenarios(scenario_dir)) or "none"
        raise ScenarioError(
            source, "<file>", str(name_or_path), f"no such scenario (known: {known})"
        )
    data = apply_overrides(read_toml(path, source), overrides)
    return scenario_from_dict(data, source)

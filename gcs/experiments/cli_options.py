"""Command-line changes to an experiment definition: --vary, --set, --runs, --seeds, --only.

Values are read like `swarmgcs run --set` values (TOML literals, else bare strings) and the
result is validated again as a definition, so a bad option is one clear error naming it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from pydantic import ValidationError

from gcs.config import ScenarioError
from gcs.config.loader import parse_override
from gcs.experiments.seeds import SeedSplit
from gcs.experiments.spec import ExperimentSpec, first_error, format_value, spec_from_dict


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
        raise ScenarioError("--vary", key, raw, first_error(exc)) from None
    return key, values


def with_cli_options(
    spec: ExperimentSpec,
    runs: int | None = None,
    vary: Sequence[tuple[str, list[Any]]] = (),
    overrides: Sequence[str] = (),
    metrics: Sequence[str] = (),
    seeds: SeedSplit | None = None,
    only: Sequence[str] = (),
) -> ExperimentSpec:
    """The definition with command-line options applied: --runs replaces the run count,
    --vary adds an axis (replacing an axis or a fixed override of the same key), --set adds
    fixed overrides (setting a varied key, or one a factor sets, is an error: it would
    silently pin the axis), --seeds picks the split, --only AXIS=L1,L2 runs only those levels
    of an axis (the paired differences need the baseline level among them)."""
    new_vary = dict(spec.vary)
    new_overrides = dict(spec.overrides)
    factor_keys = {k for levels in spec.factors.values() for lv in levels for k in lv.set}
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
        if key in factor_keys:
            raise ScenarioError("--set", key, value, "set by a factor of this experiment")
        new_overrides[key] = value
    data = spec.model_dump()
    data["vary"] = new_vary
    data["overrides"] = new_overrides
    if runs is not None:
        data["runs"] = runs
    if metrics:
        data["metrics"] = list(metrics)
    if seeds is not None:
        data["seeds"] = seeds
    for text in only:
        axis, names = _parse_only(text)
        if axis in spec.factors:
            known = [lv.name for lv in spec.factors[axis]]
            data["factors"][axis] = [lv for lv in data["factors"][axis] if lv["name"] in names]
        elif axis in spec.vary:
            known = [format_value(v) for v in spec.vary[axis]]
            data["vary"][axis] = [v for v in spec.vary[axis] if format_value(v) in names]
        else:
            raise ScenarioError(
                "--only", axis, text, "not a factor or varied key of this experiment"
            )
        missing = [n for n in names if n not in known]
        if missing:
            raise ScenarioError(
                "--only", axis, missing, f"no such level (known: {', '.join(known)})"
            )
        if axis in data["baseline"] and format_value(data["baseline"][axis]) not in names:
            data["baseline"] = {}  # the baseline level is not run: no paired differences
    return spec_from_dict(data, "command line")


def _parse_only(text: str) -> tuple[str, list[str]]:
    """`axis=level1,level2` (levels by name, varied values as tables show them)."""
    if "=" not in text:
        raise ScenarioError("--only", text, text, "expected AXIS=LEVEL1,LEVEL2")
    axis, raw = text.split("=", 1)
    names = [n.strip() for n in split_top_level(raw) if n.strip()]
    if not names:
        raise ScenarioError("--only", axis, raw, "expected at least one level")
    return axis.strip(), names

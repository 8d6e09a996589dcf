"""`swarmgcs run SCENARIO --engine mavlink|direct --out DIR`: one headless mission, results.json.

The engines themselves are gcs.engines.run (direct: lockstep in this process; mavlink: the
fleet as a child process and the control center here); this module is the command line.
"""

from __future__ import annotations

import argparse
import asyncio
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gcs.apps.common import setup_logging
from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.results import write_results
from gcs.engines.run import run_direct, run_mavlink


@dataclass(frozen=True)
class RunOutcome:
    """What a run produced."""

    results_path: Path
    summary: dict[str, Any]
    figures: list[Path]


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs run`."""
    p.add_argument("scenario", help="scenario name (config/scenarios/NAME.toml) or path")
    p.add_argument("--engine", choices=("mavlink", "direct"), default="direct")
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--duration", type=float, default=None, metavar="S", help="mission seconds")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--log-level", default="WARNING")


def effective_overrides(
    overrides: Sequence[str], seed: int | None, duration_s: float | None
) -> list[str]:
    """--seed and --duration are overrides too, so the fleet process reads the same scenario."""
    out = list(overrides)
    if seed is not None:
        out.append(f"seed={int(seed)}")
    if duration_s is not None:
        out.append(f"duration_s={float(duration_s)!r}")
    return out


def execute(args: argparse.Namespace) -> RunOutcome:
    """Run one mission on the chosen engine and write DIR/results.json (+ figures)."""
    overrides = effective_overrides(args.overrides, args.seed, args.duration)
    scenario = load_scenario(args.scenario, overrides)
    out_dir: Path = args.out
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.engine == "direct":
        summary, series, extra = run_direct(scenario)
    else:
        source = resolve_scenario_path(args.scenario)
        summary, series, extra = asyncio.run(run_mavlink(scenario, source, overrides, out_dir))
    path = write_results(out_dir, scenario.name, scenario.seed, args.engine, summary, series, extra)
    figures: list[Path] = []
    if not args.no_figures:
        from gcs.engines.figures import write_figures

        figures = write_figures(out_dir, scenario, summary, series)
    return RunOutcome(path, summary, figures)


def run_run(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    outcome = execute(args)
    print(f"wrote {outcome.results_path}")
    for fig in outcome.figures:
        print(f"wrote {fig}")
    for key, value in outcome.summary.items():
        print(f"  {key}: {value}")
    return 0

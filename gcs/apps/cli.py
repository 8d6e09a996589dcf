"""`swarmgcs` command line: one entry point, one subcommand per job.

Subcommand modules are imported lazily so `swarmgcs sim` never pays for FastAPI or viser.
Any ScenarioError ends the process with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

from gcs.config import ScenarioError

# name -> (module, add-arguments function, run function, help)
_COMMANDS: dict[str, tuple[str, str, str, str]] = {
    "sim": ("gcs.apps.sim", "add_sim_arguments", "run_sim", "run a scenario's simulated fleet"),
    "gcs": ("gcs.apps.gcs", "add_gcs_arguments", "run_gcs", "run the control center"),
    "demo": (
        "gcs.apps.demo",
        "add_demo_arguments",
        "run_demo",
        "run the whole product: fleet, GCS, faces",
    ),
    "replay": ("gcs.apps.replay", "add_replay_arguments", "run_replay", "play .tlog files back"),
    "run": ("gcs.apps.run", "add_run_arguments", "run_run", "run one mission headless"),
    "experiment": (
        "gcs.apps.experiment",
        "add_experiment_arguments",
        "run_experiment",
        "Monte Carlo sweeps on Dask",
    ),
    "report": (
        "gcs.apps.report",
        "add_report_arguments",
        "run_report",
        "an experiment directory as one HTML page",
    ),
}


def register(name: str, module: str, add_args: str, run: str, help_text: str) -> None:
    """Add a subcommand backed by `module.add_args(parser)` and `module.run(args) -> int`."""
    _COMMANDS[name] = (module, add_args, run, help_text)


def build_parser(selected: str | None = None) -> argparse.ArgumentParser:
    """The parser; only the selected subcommand's module is imported (it declares its options)."""
    parser = argparse.ArgumentParser(
        prog="swarmgcs",
        description="MAVLink ground-control station and simulator for cooperative UAV/UGV teams.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, add_args, run, help_text) in _COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name != selected:
            continue
        mod = importlib.import_module(module)
        getattr(mod, add_args)(p)
        p.set_defaults(_run=getattr(mod, run))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parse, dispatch, and turn scenario errors into exit code 2."""
    argv = list(sys.argv[1:] if argv is None else argv)
    selected = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(selected)
    args = parser.parse_args(argv)
    run: Callable[[argparse.Namespace], int] = args._run
    try:
        return int(run(args) or 0)
    except ScenarioError as exc:
        print(f"swarmgcs: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())

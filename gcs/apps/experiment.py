"""`swarmgcs experiment`: Monte Carlo sweeps of direct-engine runs on Dask distributed.

    swarmgcs experiment SCENARIO --runs N [--vary key=v1,v2 ...] [--set key=value ...]
                        [--seeds tuning|evaluation] [--scheduler tcp://HOST:PORT]
                        [--workers N] --out DIR
    swarmgcs experiment flocking_vs_apf --out DIR          # config/experiments/NAME.toml
    swarmgcs experiment path/to/definition.toml --runs 5 --out DIR
    swarmgcs report DIR                                    # DIR/report.html

The sweep itself is gcs.experiments.sweep; the exit code is 1 when any run failed, 2 for bad
input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gcs.apps.common import setup_logging
from gcs.experiments.markdown import markdown_summary
from gcs.experiments.plan import plan_sweep
from gcs.experiments.sweep import resolve_spec, run_sweep


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return value


def add_experiment_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs experiment`."""
    p.add_argument(
        "target",
        metavar="SCENARIO",
        help="scenario (name or path) or experiment definition (config/experiments/NAME.toml "
        "or a path)",
    )
    p.add_argument("--out", required=True, type=Path, metavar="DIR", help="output directory")
    p.add_argument(
        "--runs",
        type=_positive_int,
        default=None,
        metavar="N",
        help="seeds per configuration (default: the definition's, else 20)",
    )
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...",
        help="an axis of the grid (repeatable; cartesian product)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="overrides",
        help="a fixed scenario override for every run (repeatable)",
    )
    p.add_argument(
        "--seeds",
        choices=("tuning", "evaluation", "base"),
        default=None,
        help="seed split (docs/evaluation.md; default: the definition's, else tuning)",
    )
    p.add_argument(
        "--seed", type=int, default=None, help="base seed of the 'base' split (ad-hoc sweeps)"
    )
    p.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="AXIS=L1,L2",
        help="run only these levels of a factor or varied key (repeatable)",
    )
    p.add_argument(
        "--keep",
        choices=("none", "first", "all"),
        default=None,
        help="runs that keep results.json for the report's figures (default: the definition's)",
    )
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="S",
        help="mission seconds (same as --set duration_s=S)",
    )
    p.add_argument(
        "--metrics",
        default=None,
        metavar="M1,M2",
        help="headline metrics for summary.md and the plots",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="Dask scheduler (tcp://HOST:PORT); default: a LocalCluster here",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="LocalCluster worker processes (default: one per core)",
    )
    p.add_argument(
        "--dashboard",
        action="store_true",
        help="LocalCluster: serve the Dask dashboard on a free 127.0.0.1 port",
    )
    p.add_argument("--no-plots", action="store_true", help="skip comparison.png")
    p.add_argument("--log-level", default="WARNING")


def run_experiment(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    metrics = [m.strip() for m in (args.metrics or "").split(",") if m.strip()]
    spec = resolve_spec(
        args.target,
        args.runs,
        args.vary,
        args.overrides,
        args.seed,
        args.duration,
        metrics,
        args.seeds,
        args.only,
    )
    if args.keep is not None:
        spec = spec.model_copy(update={"keep_results": args.keep})
    plan = plan_sweep(spec, out_dir=args.out)
    print(
        f"{spec.name}: {len(plan.configurations)} configuration(s) x {spec.runs} seed(s) = "
        f"{len(plan.tasks)} runs of {plan.scenario_path.stem}",
        file=sys.stderr,
        flush=True,
    )
    outcome = run_sweep(
        plan, args.out, args.scheduler, args.workers, args.dashboard, not args.no_plots
    )
    for f in outcome.files.values():
        print(f"wrote {f}")
    md = markdown_summary(plan, outcome.summaries, outcome.records, outcome.diffs)
    print(md.split("\n## ", 1)[0].rstrip())
    if outcome.failed:
        print(
            f"swarmgcs: {len(outcome.failed)}/{len(outcome.records)} runs failed "
            f"(see {outcome.files['runs']})",
            file=sys.stderr,
        )
        return 1
    return 0

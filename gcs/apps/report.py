"""`swarmgcs report DIR [--out FILE]`: an experiment's output directory as one HTML page.

The page itself is gcs.experiments.report; every README figure comes from such a page.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gcs.apps.common import setup_logging


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs report`."""
    p.add_argument(
        "dir", type=Path, metavar="DIR", help="output directory of `swarmgcs experiment`"
    )
    p.add_argument(
        "--out", type=Path, default=None, metavar="FILE", help="the page (default DIR/report.html)"
    )
    p.add_argument("--log-level", default="WARNING")


def run_report(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    from gcs.experiments.report import write_report

    setup_logging(args.log_level)
    if not (args.dir / "experiment.json").is_file():
        print(f"swarmgcs: {args.dir}: no experiment.json (not an experiment output directory)")
        return 2
    path = write_report(args.dir, args.out)
    print(f"wrote {path}")
    return 0

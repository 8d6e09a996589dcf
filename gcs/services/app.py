"""`swarmgcs gcs SCENARIO`: run the control center for a scenario until Ctrl-C / SIGTERM."""

from __future__ import annotations

import argparse
import asyncio
import logging
import signal

from gcs.cliutil import host_port, setup_logging
from gcs.config import load_scenario
from gcs.services.control_center import ControlCenter
from gcs.services.fleet_table import render_fleet

log = logging.getLogger("swarmgcs.gcs")


def add_gcs_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs gcs`."""
    p.add_argument("scenario", help="scenario name (config/scenarios/NAME.toml) or path")
    p.add_argument(
        "--listen",
        type=host_port,
        default=None,
        metavar="HOST:PORT",
        help="UDP address for the fleet (default from the scenario: 127.0.0.1:14550); "
        "binding 0.0.0.0 is an explicit choice",
    )
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    p.add_argument(
        "--time-scale", type=float, default=None, help="override the scenario time scale"
    )
    p.add_argument("--status-every", type=float, default=10.0, help="fleet table period (s, wall)")
    p.add_argument("--log-level", default="INFO")


def install_stop_signals(stop: asyncio.Event) -> None:
    """SIGINT/SIGTERM set the stop event (clean shutdown instead of a traceback)."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)


async def serve_gcs(args: argparse.Namespace) -> int:
    """Run until a stop signal; log discoveries and a periodic fleet table."""
    overrides = list(args.overrides)
    if args.time_scale is not None:
        overrides.append(f"time_scale={args.time_scale}")
    scenario = load_scenario(args.scenario, overrides)
    stop = asyncio.Event()
    install_stop_signals(stop)
    async with ControlCenter(scenario, listen=args.listen) as cc:
        while not stop.is_set():
            try:
                await asyncio.wait_for(stop.wait(), args.status_every)
            except TimeoutError:
                snap = cc.store.snapshot()
                if snap:
                    log.info(
                        "fleet (%d vehicles):\n%s",
                        len(snap),
                        render_fleet(snap.values(), cc.clock.now_s()),
                    )
                else:
                    log.info("no vehicles yet on %s", cc.addresses)
    return 0


def run_gcs(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    return asyncio.run(serve_gcs(args))

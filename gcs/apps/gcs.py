"""`swarmgcs gcs SCENARIO`: the control center with its faces (REST API + dashboard, 3D view).

Binds 127.0.0.1 by default (UDP for the fleet, HTTP 8080, viser 8081); the faces are put on
the runtime by gcs.api.serve.start_faces (token handling is described there).
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import signal
import sys

from gcs.api.serve import announce, start_faces
from gcs.apps.common import host_port, setup_logging
from gcs.config import load_scenario
from gcs.config.scenario import Scenario
from gcs.services.fleet_table import render_fleet
from gcs.services.runtime import GcsRuntime, RuntimeOptions

log = logging.getLogger("swarmgcs.gcs")

DEFAULT_HTTP = ("127.0.0.1", 8080)
DEFAULT_VISER_PORT = 8081
DEFAULT_DATA_DIR = "~/.local/share/swarmgcs"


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
    p.add_argument(
        "--http",
        type=host_port,
        default=DEFAULT_HTTP,
        metavar="HOST:PORT",
        help="REST API + dashboard address (default 127.0.0.1:8080)",
    )
    p.add_argument("--no-http", action="store_true", help="no API or dashboard")
    p.add_argument(
        "--viser-port",
        type=int,
        default=DEFAULT_VISER_PORT,
        metavar="N",
        help="3D view port on the --http host (default 8081; viser takes the next free one)",
    )
    p.add_argument("--no-viser", action="store_true", help="no 3D view")
    p.add_argument(
        "--token-file",
        default=RuntimeOptions.token_file,
        help="API token file, created 0600 with a fresh token if missing "
        "(default ~/.config/swarmgcs/api.token)",
    )
    p.add_argument(
        "--inject-token",
        action="store_true",
        help="embed the token in the dashboard page (loopback only; for demos)",
    )
    p.add_argument(
        "--cors-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="allow a cross-origin web client (repeatable; CORS is closed by default)",
    )
    p.add_argument(
        "--allow-host",
        action="append",
        default=None,
        metavar="HOST",
        help="Host header to accept (repeatable; default: the bind address and localhost)",
    )
    p.add_argument(
        "--data-dir",
        default=DEFAULT_DATA_DIR,
        metavar="DIR",
        help="mission database (SQLite, WAL) and .tlog files; missions left active by a "
        f"crashed control center are resumed from it (default {DEFAULT_DATA_DIR})",
    )
    p.add_argument("--no-data", action="store_true", help="keep no database or .tlogs")
    p.add_argument(
        "--start-mission",
        action="store_true",
        help="create and start the scenario's mission once its whole fleet is discovered",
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


def runtime_options(args: argparse.Namespace) -> RuntimeOptions:
    """RuntimeOptions from the command line."""
    return RuntimeOptions(
        listen=args.listen,
        http=None if args.no_http else args.http,
        viser_port=None if args.no_viser else args.viser_port,
        token_file=args.token_file,
        data_dir=None if args.no_data else args.data_dir,
    )


async def serve_gcs(args: argparse.Namespace) -> int:
    """Run until a stop signal; log discoveries and a periodic fleet table."""
    overrides = list(args.overrides)
    if args.time_scale is not None:
        overrides.append(f"time_scale={args.time_scale}")
    scenario = load_scenario(args.scenario, overrides)
    stop = asyncio.Event()
    install_stop_signals(stop)
    async with GcsRuntime(scenario, runtime_options(args)) as runtime:
        faces = await start_faces(
            runtime,
            inject_token=args.inject_token,
            cors_origins=tuple(args.cors_origin),
            allowed_hosts=tuple(args.allow_host) if args.allow_host else None,
        )
        announce(faces)
        cc = runtime.cc
        if args.start_mission and not runtime.missions.active():
            runtime.cc.spawn(_start_when_fleet_ready(runtime, scenario), "start-mission")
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


async def _start_when_fleet_ready(runtime: GcsRuntime, scenario: Scenario) -> None:
    """--start-mission: wait for the scenario's fleet, then create and start its mission."""
    while len(runtime.cc.store.records) < scenario.vehicle_count:
        await asyncio.sleep(0.1)
    mission = runtime.missions.create(scenario)
    await runtime.missions.act(mission.id, "start")
    log.info("mission %s started (%s)", mission.id, scenario.mission)


def run_gcs(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    try:
        return asyncio.run(serve_gcs(args))
    except OSError as exc:  # a taken port, mostly: one line, not a traceback
        print(f"swarmgcs gcs: {exc}", file=sys.stderr)
        return 1

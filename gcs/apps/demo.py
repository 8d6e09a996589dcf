"""`swarmgcs demo [SCENARIO]`: the whole product on one machine.

Starts the simulated fleet (a child process), the control center with its faces (REST API,
dashboard, 3D view when available), prints the URLs, runs the scenario's mission and shows the
live fleet as a table refreshed in the terminal. Ctrl-C (or SIGTERM) stops everything cleanly:
the mission is aborted (vehicles hold), the fleet process is stopped, sockets are closed.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import logging
import sys
import time
from pathlib import Path

from gcs.api.serve import attach_faces
from gcs.api.truth import TruthLogTail
from gcs.apps.common import host_port, setup_logging
from gcs.apps.gcs import install_stop_signals
from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.config.timescale import wall_safe_overrides
from gcs.domain.mission import TERMINAL, MissionState
from gcs.engines.fleet_process import FleetProcess
from gcs.services.fleet_table import render_fleet
from gcs.services.runtime import GcsRuntime, RuntimeOptions

log = logging.getLogger("swarmgcs.demo")

DEFAULT_SCENARIO = "search"
BAR_WIDTH = 30


def add_demo_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs demo`."""
    p.add_argument(
        "scenario",
        nargs="?",
        default=DEFAULT_SCENARIO,
        help=f"scenario (default: {DEFAULT_SCENARIO})",
    )
    p.add_argument(
        "--time-scale",
        type=float,
        default=None,
        help="override the scenario's demo time scale ([demo] time_scale)",
    )
    p.add_argument("--listen", type=host_port, default=("127.0.0.1", 0), metavar="HOST:PORT")
    p.add_argument("--http", type=host_port, default=("127.0.0.1", 8080), metavar="HOST:PORT")
    p.add_argument("--viser-port", type=int, default=8081)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    p.add_argument("--exit-after-mission", action="store_true", help="stop when the mission ends")
    p.add_argument(
        "--log-dir", type=Path, default=Path("runs/demo"), help="fleet log and truth directory"
    )
    p.add_argument(
        "--data-dir",
        default=None,
        metavar="DIR",
        help="mission database and .tlogs (default: none)",
    )
    p.add_argument("--log-level", default="WARNING")


def demo_overrides(name: str, user: list[str], time_scale: float | None) -> list[str]:
    """The demo's overrides: its time scale (the option, else the scenario's [demo] one),
    wall-safe timeouts for it, then the user's own --set (which win)."""
    base = load_scenario(name, user)
    scale = time_scale if time_scale is not None else base.demo.time_scale
    scaled = load_scenario(name, [*user, f"time_scale={scale!r}"])
    return [f"time_scale={scale!r}", *wall_safe_overrides(scaled, scale), *user]


def progress_line(t_s: float, duration_s: float, time_scale: float, wall_s: float) -> str:
    """'[#####-----]  34 %  2450/7200 s mission time  x12  ~6.6 min left'."""
    frac = min(1.0, max(0.0, t_s / duration_s)) if duration_s > 0 else 0.0
    filled = round(frac * BAR_WIDTH)
    left_s = (duration_s - t_s) / time_scale if time_scale > 0 else float("inf")
    eta = f"~{left_s / 60:.1f} min left" if left_s >= 90 else f"~{max(left_s, 0):.0f} s left"
    return (
        f"[{'#' * filled}{'-' * (BAR_WIDTH - filled)}] {100 * frac:4.0f} %  "
        f"{t_s:.0f}/{duration_s:g} s mission time  x{time_scale:g}  {eta}  (wall {wall_s:.0f} s)"
    )


def _status_block(rt: GcsRuntime, mission_id: str | None, started: float) -> str:
    lines = []
    wall = time.monotonic() - started
    if mission_id is None:
        n, want = len(rt.cc.store.records), rt.scenario.vehicle_count
        lines.append(f"waiting for the fleet: {n}/{want} vehicles discovered (wall {wall:.0f} s)")
    else:
        m = rt.missions.get(mission_id)
        prog = m.program
        t = getattr(prog, "mission_time", lambda: 0.0)() if prog else 0.0
        head = f"mission {m.id} ({m.record.kind}, {m.scenario.name}): {m.record.state.value}"
        if m.record.reason:
            head += f" ({m.record.reason})"
        if prog is not None:
            summary = prog.metrics().get("summary", {})
            shown = [
                f"{k}={v:.3g}"
                for k, v in summary.items()
                if isinstance(v, (int, float)) and not isinstance(v, bool)
            ]
            head += ("  " + "  ".join(shown[:5])) if shown else ""
        lines.append(head)
        lines.append(progress_line(t, m.scenario.duration_s, m.scenario.time_scale, wall))
    lines.append(render_fleet(rt.cc.store.snapshot().values(), rt.cc.clock.now_s()))
    return "\n".join(lines)


async def serve_demo(args: argparse.Namespace) -> int:
    """Run the demo until Ctrl-C (or the mission's end with --exit-after-mission)."""
    overrides = demo_overrides(args.scenario, list(args.overrides), args.time_scale)
    scenario = load_scenario(args.scenario, overrides)
    source = resolve_scenario_path(args.scenario)
    stop = asyncio.Event()
    install_stop_signals(stop)
    options = RuntimeOptions(
        listen=args.listen, http=args.http, viser_port=args.viser_port, data_dir=args.data_dir
    )
    tty = sys.stdout.isatty()
    started = time.monotonic()
    async with GcsRuntime(scenario, options) as rt:
        urls = await attach_faces(rt, options)
        port = rt.cc.addresses[0][1]
        truth_path = args.log_dir / "truth.jsonl"
        fleet = FleetProcess(
            source,
            ("127.0.0.1", port),
            overrides=overrides,
            log_path=args.log_dir / "sim.log",
            extra_args=["--truth-log", str(truth_path)],
            own_session=True,
        ).start()
        # the dashboard's "true targets" overlay (shown only when the operator asks); the
        # control center's planners never read it
        rt.truth = TruthLogTail(truth_path)
        print(f"swarmgcs demo: {scenario.name} ({scenario.description})")
        print(f"  time scale:     x{scenario.time_scale:g} ({' '.join(overrides[:4])})")
        print(
            f"  fleet:          {scenario.uav.count} UAVs + {scenario.ugv.count} UGVs -> udp://127.0.0.1:{port}"
        )
        for name, url in urls.items():
            print(f"  {name + ':':<15} {url}")
        print("  Ctrl-C stops everything.", flush=True)
        mission_id: str | None = None
        last_print = 0.0
        try:
            while not stop.is_set():
                if not fleet.running:
                    print(
                        f"the fleet process exited; see {args.log_dir / 'sim.log'}", file=sys.stderr
                    )
                    return 1
                if mission_id is None and len(rt.cc.store.records) >= scenario.vehicle_count:
                    mission = rt.missions.create(scenario)
                    await rt.missions.act(mission.id, "start")
                    mission_id = mission.id
                if mission_id is not None and args.exit_after_mission:
                    state = rt.missions.get(mission_id).record.state
                    if state in TERMINAL:
                        print(_status_block(rt, mission_id, started), flush=True)
                        return 0 if state == MissionState.COMPLETED else 1
                now = time.monotonic()
                if now - last_print >= (1.0 if tty else 5.0):
                    last_print = now
                    block = _status_block(rt, mission_id, started)
                    if tty:  # the whole screen: mission, progress, fleet table
                        print("\x1b[2J\x1b[H" + block, flush=True)
                    else:  # a log: the mission and its progress line only
                        print("\n".join(block.split("\n")[:2]), flush=True)
                with contextlib.suppress(TimeoutError):
                    await asyncio.wait_for(stop.wait(), 0.25)
        finally:
            active = rt.missions.active()
            if active is not None:
                await rt.missions.act(active.id, "abort")
            fleet.stop()
            print("swarmgcs demo: stopped", flush=True)
    return 0


def run_demo(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    return asyncio.run(serve_demo(args))

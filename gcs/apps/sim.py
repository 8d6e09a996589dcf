"""`swarmgcs sim SCENARIO [--gcs HOST:PORT] [--api-base-port N] [--time-scale X]`.

Runs every vehicle of the scenario in this process until Ctrl-C / SIGTERM (exit 0). A bad
scenario is one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from types import FrameType

from gcs.apps.common import host_port, positive_float
from gcs.config import ScenarioError, load_scenario


def _remote(text: str) -> tuple[str, int]:
    """A HOST:PORT to send to (port 0 is not an address)."""
    host, port = host_port(text)
    if port == 0:
        raise argparse.ArgumentTypeError(f"{text!r}: port 0 is not a destination")
    return host, port


def _port(text: str) -> int:
    return _remote(f"127.0.0.1:{text}")[1]


def add_sim_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs sim`."""
    parser.add_argument("scenario", metavar="SCENARIO", help="scenario name or TOML path")
    parser.add_argument(
        "--gcs", type=_remote, default=None, metavar="HOST:PORT",
        help="control center address (default: the scenario's link.gcs_host:gcs_port)",
    )  # fmt: skip
    parser.add_argument(
        "--api-base-port", type=_port, default=None, metavar="N",
        help="also send vehicle i's telemetry to 127.0.0.1:N+i (MAVSDK / MAVProxy)",
    )  # fmt: skip
    parser.add_argument(
        "--time-scale", type=positive_float, default=None, metavar="X",
        help="simulated seconds per wall second (default: the scenario's time_scale)",
    )  # fmt: skip
    parser.add_argument(
        "--truth-log", default=None, metavar="PATH",
        help="write ground truth (positions, targets, violations) as JSON lines, 1 Hz sim",
    )  # fmt: skip
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a scenario field (dotted key), repeatable",
    )  # fmt: skip


def run_sim(args: argparse.Namespace) -> int:
    """Start the fleet and serve until a signal arrives."""
    from vehicles_sim.runner import SimRunner, slot_summary  # lazy: keeps --help fast

    try:
        scenario = load_scenario(args.scenario, getattr(args, "overrides", []) or [])
    except ScenarioError as exc:
        print(f"swarmgcs sim: {exc}", file=sys.stderr)
        return 2
    try:
        runner = SimRunner(
            scenario, gcs=args.gcs, api_base_port=args.api_base_port, time_scale=args.time_scale
        )
    except (OSError, ValueError) as exc:
        print(f"swarmgcs sim: cannot start the fleet: {exc}", file=sys.stderr)
        return 2
    stop = threading.Event()

    def _on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    previous = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    truth = None
    if getattr(args, "truth_log", None):
        from vehicles_sim.truth_log import TruthLog

        truth = TruthLog(runner, args.truth_log)
        runner.step_hooks.append(truth)
    try:
        runner.start()
        host, port = runner.gcs
        print(
            f"swarmgcs sim: {scenario.name}: {slot_summary(runner.slots)} -> {host}:{port}, "
            f"time_scale {runner.time_scale:g}",
            flush=True,
        )
        while not stop.wait(0.5):
            pass
    finally:
        runner.stop()
        if truth is not None:
            truth.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
    print(f"swarmgcs sim: stopped after {runner.t_s:.1f} s simulated", flush=True)
    return 0

"""`swarmgcs replay TLOG... [--speed X]`: play recorded MAVLink back into the control center.

The frames of one or more .tlog files (ours, MAVProxy's or QGroundControl's) are merged by
timestamp and fed, at `speed` times the recorded pace, into a passive control center (it
listens only: no heartbeats, commands or time sync go anywhere), so the fleet store, the API,
the dashboard and the 3D view show the recorded fleet as it was. Frames the ground station
itself sent (system id 255) are skipped: they are not vehicle state.
"""

from __future__ import annotations

import argparse
import asyncio
import heapq
import logging
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from gcs.apps.common import host_port, positive_float, setup_logging
from gcs.apps.gcs import install_stop_signals
from gcs.config import load_scenario
from gcs.services.fleet_table import render_fleet
from gcs.services.runtime import GcsRuntime, RuntimeOptions
from gcs.store.tlog import read_tlog

log = logging.getLogger("swarmgcs.replay")

GCS_SYSID = 255


@dataclass
class ReplayStats:
    """What a replay fed."""

    frames: int = 0
    skipped_gcs: int = 0
    duration_s: float = 0.0


def merged_frames(paths: list[Path]) -> Iterator[tuple[int, int, bytes]]:
    """(timestamp_us, file index, frame) over all files, in timestamp order."""
    streams = [((ts, k, frame) for ts, frame in read_tlog(p)) for k, p in enumerate(paths)]
    return heapq.merge(*streams, key=lambda item: item[0])


def frame_sysid(frame: bytes) -> int:
    """Source system id of a MAVLink 1/2 frame."""
    return frame[5] if frame[0] == 0xFD else frame[3]


async def replay_into(
    runtime: GcsRuntime, paths: list[Path], speed: float, stop: asyncio.Event | None = None
) -> ReplayStats:
    """Feed the frames into the runtime's control center at speed x the recorded pace."""
    stats = ReplayStats()
    cc = runtime.cc
    wall0 = time.monotonic()
    t0: int | None = None
    for ts, k, frame in merged_frames(paths):
        if stop is not None and stop.is_set():
            break
        if len(frame) < 10:
            continue
        sysid = frame_sysid(frame)
        if sysid == GCS_SYSID:
            stats.skipped_gcs += 1
            continue
        if t0 is None:
            t0 = ts
        due = wall0 + (ts - t0) / 1e6 / speed
        delay = due - time.monotonic()
        if delay > 0.002:
            await asyncio.sleep(delay)
        # one address per (file, sysid): keeps each recorded vehicle's parser separate
        cc._on_datagram(0, frame, (f"tlog{k}", sysid))
        stats.frames += 1
        stats.duration_s = (ts - t0) / 1e6
    return stats


def add_replay_arguments(p: argparse.ArgumentParser) -> None:
    """Options of `swarmgcs replay`."""
    p.add_argument("tlogs", nargs="+", type=Path, metavar="TLOG")
    p.add_argument("--speed", type=positive_float, default=1.0, help="x recorded pace (default 1)")
    p.add_argument(
        "--scenario",
        default="heterogeneous",
        help="scenario for home and map (default heterogeneous)",
    )
    p.add_argument("--http", type=host_port, default=("127.0.0.1", 8080), metavar="HOST:PORT")
    p.add_argument("--no-http", action="store_true")
    p.add_argument("--viser-port", type=int, default=8081)
    p.add_argument("--no-viser", action="store_true")
    p.add_argument("--exit-at-end", action="store_true", help="stop when the logs are played")
    p.add_argument("--log-level", default="WARNING")


async def serve_replay(args: argparse.Namespace) -> int:
    """Replay until the end (with --exit-at-end) or Ctrl-C."""
    missing = [str(p) for p in args.tlogs if not p.is_file()]
    if missing:
        print(f"swarmgcs replay: no such file: {', '.join(missing)}", file=sys.stderr)
        return 2
    scenario = load_scenario(args.scenario, [f"time_scale={args.speed!r}"])
    options = RuntimeOptions(
        listen=("127.0.0.1", 0),
        http=None if args.no_http else args.http,
        viser_port=None if args.no_viser else args.viser_port,
        passive=True,
    )
    stop = asyncio.Event()
    install_stop_signals(stop)
    async with GcsRuntime(scenario, options) as rt:
        from gcs.api.serve import attach_faces

        urls = await attach_faces(rt, options) if (options.http or options.viser_port) else {}
        print(f"swarmgcs replay: {len(args.tlogs)} log(s) at {args.speed:g}x")
        for name, url in urls.items():
            print(f"  {name + ':':<12} {url}")
        stats = await replay_into(rt, list(args.tlogs), args.speed, stop)
        print(
            f"played {stats.frames} frames ({stats.duration_s:.1f} s recorded, "
            f"{stats.skipped_gcs} ground-station frames skipped), "
            f"{len(rt.cc.store.records)} vehicles"
        )
        print(render_fleet(rt.cc.store.snapshot().values(), rt.cc.clock.now_s()), flush=True)
        if not args.exit_at_end:
            await stop.wait()
    return 0


def run_replay(args: argparse.Namespace) -> int:
    """Entry point for the subcommand."""
    setup_logging(args.log_level)
    return asyncio.run(serve_replay(args))

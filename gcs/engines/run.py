"""The two run engines behind `swarmgcs run` and the experiments.

- direct: the mission's planners step the simulator's models in this process, lockstep,
  deterministic for a seed (gcs.engines.direct_flocking / direct_search).
- mavlink: the product path. The simulated fleet runs as a child process (`swarmgcs sim`), the
  control center (this process) discovers it over UDP, runs the mission program, and stops the
  fleet after. Metrics come from telemetry, which is all the control center knows.
Both give the same (summary, series, extra) for results.json (gcs.engines.results).
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gcs.config import Scenario
from gcs.domain.mission import MissionState
from gcs.engines.fleet_process import FleetProcess
from gcs.services.programs.search import SearchProgram
from gcs.services.runtime import GcsRuntime, RuntimeOptions

log = logging.getLogger("swarmgcs.run")


def run_direct(
    scenario: Scenario, flight: str = "3dof", snapshots_s: Sequence[float] = ()
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """(summary, series, extra) of an in-process lockstep run.

    flight ("3dof" or "kinematic") and snapshots_s (search-map snapshot times) apply to the
    search mission; the flocking engine always flies the 3-DOF model.
    """
    if flight not in ("3dof", "kinematic"):
        raise ValueError(f"flight: expected '3dof' or 'kinematic', got {flight!r}")
    if scenario.mission == "flocking":
        from gcs.engines.direct_flocking import run_direct_flocking

        fr = run_direct_flocking(scenario, seed=scenario.seed)
        return fr.summary, fr.series, {}
    if scenario.mission == "search":
        from gcs.engines.direct_search import run_direct_search

        sr = run_direct_search(
            scenario,
            seed=scenario.seed,
            flight=flight,  # type: ignore[arg-type]
            snapshots_s=snapshots_s,
        )
        return sr.summary, sr.series, dict(sr.extra)
    raise ValueError(
        f"the direct engine runs flocking or search missions, not {scenario.mission!r}"
    )


async def run_mavlink(
    scenario: Scenario,
    source: Path,
    overrides: Sequence[str],
    out_dir: Path,
    discovery_timeout_s: float = 30.0,
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Fleet process + control center + mission program; (summary, series, extra)."""
    async with GcsRuntime(scenario, RuntimeOptions(listen=("127.0.0.1", 0))) as rt:
        port = rt.cc.addresses[0][1]
        truth_path = out_dir / "truth.jsonl"
        fleet = FleetProcess(
            source,
            ("127.0.0.1", port),
            overrides=overrides,
            log_path=out_dir / "sim.log",
            extra_args=["--truth-log", str(truth_path)],
        ).start()
        try:
            want = scenario.vehicle_count
            deadline = time.monotonic() + discovery_timeout_s
            while len(rt.cc.store.records) < want:
                if not fleet.running:
                    raise RuntimeError(
                        f"the fleet process exited early (see {out_dir / 'sim.log'})"
                    )
                if time.monotonic() > deadline:
                    raise RuntimeError(
                        f"only {len(rt.cc.store.records)}/{want} vehicles found in "
                        f"{discovery_timeout_s:g} s"
                    )
                await asyncio.sleep(0.05)
            mission = rt.missions.create(scenario, seed=scenario.seed)
            await rt.missions.act(mission.id, "start")
            await _watch(rt, mission.id, scenario.duration_s)
            mission = rt.missions.get(mission.id)
            if mission.record.state != MissionState.COMPLETED:
                raise RuntimeError(f"mission {mission.record.state}: {mission.record.reason}")
            assert mission.program is not None
            summary, series = mission.program.results()
            scoring: dict[str, Any] = {}
            if scenario.mission == "search":
                from gcs.engines.search_scoring import score_search

                fleet.stop()  # flushes the truth log
                assert isinstance(mission.program, SearchProgram)
                summary, scoring = score_search(
                    scenario, summary, mission.program.declared, truth_path
                )
            extra = {
                "scoring": scoring,
                "mavlink": {
                    "vehicles": len(rt.cc.store.records),
                    "link": dataclasses.asdict(rt.cc.peers[0].counters),
                    "events": [
                        {
                            "t_s": e.t_s,
                            "kind": e.kind,
                            "vehicle": str(e.vehicle),
                            "detail": e.detail,
                        }
                        for e in list(rt.cc.store.events)[-200:]
                    ],
                },
            }
            return summary, series, extra
        finally:
            fleet.stop()


async def _watch(rt: GcsRuntime, mission_id: str, duration_s: float) -> None:
    """Wait for the mission, with a progress bar on a terminal and log lines otherwise."""
    mission = rt.missions.get(mission_id)
    task = mission.task
    assert task is not None
    tty = sys.stderr.isatty()
    bar = None
    if tty:
        from tqdm import tqdm

        bar = tqdm(total=round(duration_s), unit="s", desc=f"{mission.scenario.name} (mavlink)")
    last_log = -1e9
    while not task.done():
        await asyncio.sleep(0.25)
        prog = mission.program
        t = getattr(prog, "mission_time", lambda: 0.0)()
        if bar is not None:
            bar.n = min(round(t), bar.total)
            bar.refresh()
        elif time.monotonic() - last_log > 10:
            last_log = time.monotonic()
            print(f"mission {mission_id}: {t:7.1f}/{duration_s:g} s", file=sys.stderr, flush=True)
    if bar is not None:
        bar.close()
    await rt.missions.wait(mission_id)

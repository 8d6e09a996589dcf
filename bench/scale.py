"""The fleet at scale over MAVLink: the largest fleet that holds real time on this machine.

For each size (N UGVs + N/2 UAVs, the `scale` scenario's flocking mission at time_scale 1)
the simulated fleet runs in its own process and the control center in this one. A size holds
real time when, over the mission:
- telemetry is fresh: the newest state of every vehicle is at most 1 s old (vehicle time),
  i.e. no backlog builds in the control center;
- the control loop is on time: 95 % of the plans go out within half a period of their slot;
- the control center's event loop stays below 90 % of a core;
- the simulator keeps pace (vehicle time advances >= 0.97 s per wall second).
Reported: control-step (planner) time, GCS CPU per vehicle, planner CPU, telemetry age.

    python bench/scale.py [--sizes 10,30,100,200] [--seconds 25]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import psutil

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.domain.state import LinkState
from gcs.engines.fleet_process import FleetProcess
from gcs.services.runtime import GcsRuntime, RuntimeOptions


@dataclass
class ScaleResult:
    """One fleet size."""

    ugvs: int
    uavs: int
    links: int
    discovered: int
    plans: int
    control_ms_median: float
    control_ms_p95: float
    late_p95_s: float
    telemetry_age_p99_s: float
    gcs_cpu: float
    planner_cpu: float
    sim_pace: float
    period_s: float

    @property
    def vehicles(self) -> int:
        """UGVs + UAVs."""
        return self.ugvs + self.uavs

    @property
    def holds(self) -> bool:
        """Real time held, by the criteria in the module docstring."""
        return (
            self.discovered == self.vehicles
            and self.telemetry_age_p99_s <= 1.0
            and self.late_p95_s <= 0.5 * self.period_s
            and self.gcs_cpu <= 0.9
            and self.sim_pace >= 0.97
        )


async def measure(n_ugv: int, seconds: float) -> ScaleResult:
    """Run one size and measure it."""
    n_uav = max(1, n_ugv // 2)
    overrides = [
        f"ugv.count={n_ugv}",
        f"uav.count={n_uav}",
        "time_scale=1",
        f"duration_s={seconds}",
    ]
    scenario = load_scenario("scale", overrides)
    me = psutil.Process(os.getpid())
    async with GcsRuntime(scenario, RuntimeOptions(listen=("127.0.0.1", 0))) as rt:
        port = rt.cc.addresses[0][1]
        with FleetProcess(resolve_scenario_path("scale"), ("127.0.0.1", port), overrides=overrides):
            deadline = time.monotonic() + 60
            while len(rt.cc.store.records) < scenario.vehicle_count and time.monotonic() < deadline:
                await asyncio.sleep(0.1)
            mission = rt.missions.create(scenario)
            await rt.missions.act(mission.id, "start")
            prog = mission.program
            while getattr(prog, "planner", None) is None or not prog.clock.started:
                if mission.task is not None and mission.task.done():
                    break
                await asyncio.sleep(0.1)
            planner = psutil.Process(prog.planner.pid) if prog.planner is not None else None
            cpu0, pcpu0, wall0 = (
                me.cpu_times(),
                planner.cpu_times() if planner else None,
                time.monotonic(),
            )
            vt0 = _vehicle_time(rt)
            ages: list[float] = []
            while mission.task is not None and not mission.task.done():
                await asyncio.sleep(1.0)
                ages.extend(_telemetry_ages(rt))
                if planner is not None and planner.is_running():
                    pcpu1 = planner.cpu_times()
                cpu1, wall1, vt1 = me.cpu_times(), time.monotonic(), _vehicle_time(rt)
            await rt.missions.wait(mission.id)
    wall = wall1 - wall0
    plans = len(prog.recorder.control_ms)
    ms = np.asarray(prog.recorder.control_ms) if plans else np.array([np.nan])
    late = np.asarray(prog.plan_lateness_s) if prog.plan_lateness_s else np.array([np.inf])
    return ScaleResult(
        ugvs=n_ugv,
        uavs=n_uav,
        links=rt.cc.n_links,
        discovered=len(rt.cc.store.records),
        plans=plans,
        control_ms_median=float(np.median(ms)),
        control_ms_p95=float(np.percentile(ms, 95)),
        late_p95_s=float(np.percentile(late, 95)),
        telemetry_age_p99_s=float(np.percentile(ages, 99)) if ages else float("inf"),
        gcs_cpu=(cpu1.user + cpu1.system - cpu0.user - cpu0.system) / wall,
        planner_cpu=(
            (pcpu1.user + pcpu1.system - pcpu0.user - pcpu0.system) / wall
            if planner and pcpu0
            else 0.0
        ),
        sim_pace=(vt1 - vt0) / wall,
        period_s=scenario.flocking.period_s if scenario.flocking else 1.0,
    )


def _vehicle_time(rt: GcsRuntime) -> float:
    times = [s.time_boot_s for s in rt.cc.store.snapshot().values() if s.time_boot_s is not None]
    return max(times) if times else 0.0


def _telemetry_ages(rt: GcsRuntime) -> list[float]:
    """Age of each connected vehicle's newest state, in vehicle time."""
    now = rt.cc.clock.now_s()
    out = []
    for s in rt.cc.store.snapshot().values():
        if (
            s.link_state == LinkState.CONNECTED
            and s.pos_time_s is not None
            and s.clock_offset_s is not None
        ):
            out.append(max(0.0, (now - s.clock_offset_s) - s.pos_time_s))
    return out


def main() -> None:
    """Measure each size and print the table and the headline."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", default="10,30,100,200", help="UGV counts (UAVs = half)")
    ap.add_argument("--seconds", type=float, default=25.0, help="mission length per size")
    args = ap.parse_args()
    sizes = [int(x) for x in args.sizes.split(",")]
    cols = (
        "UGV+UAV", "links", "found", "plans", "step ms", "p95 ms", "late p95 s",
        "telem age p99 s", "GCS core", "%core/veh", "planner", "sim pace", "holds",
    )  # fmt: skip
    print(" | ".join(cols))
    best = None
    for n in sizes:
        r = asyncio.run(measure(n, args.seconds))
        row = (
            f"{r.ugvs}+{r.uavs}", r.links, r.discovered, r.plans, f"{r.control_ms_median:.1f}",
            f"{r.control_ms_p95:.1f}", f"{r.late_p95_s:.3f}", f"{r.telemetry_age_p99_s:.3f}",
            f"{r.gcs_cpu:.2f}", f"{100 * r.gcs_cpu / r.vehicles:.3f}", f"{r.planner_cpu:.2f}",
            f"{r.sim_pace:.3f}", "yes" if r.holds else "no",
        )  # fmt: skip
        print(" | ".join(str(x) for x in row), flush=True)
        if r.holds:
            best = r
    if best is None:
        print("no tested fleet held real time on this machine")
    else:
        print(
            f"largest fleet holding real time here: {best.ugvs} UGVs + {best.uavs} UAVs "
            f"({best.vehicles} vehicles), control step {best.control_ms_median:.1f} ms median, "
            f"GCS {100 * best.gcs_cpu / best.vehicles:.3f} % of a core per vehicle"
        )


if __name__ == "__main__":
    main()

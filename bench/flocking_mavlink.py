"""The paper scenario over MAVLink for several seeds: convergence median and the UAV band.

Each run is the product path (fleet process, UDP, TIMESYNC clocks, planner process) at a
modest time scale, 130 s including the 90-degree leader turn (60-120 s).

    python bench/flocking_mavlink.py [--seeds 5] [--time-scale 2.5]
"""

from __future__ import annotations

import argparse
import asyncio
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.run import run_mavlink


def main() -> None:
    """Run the seeds and print one line each and the medians."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time-scale", type=float, default=2.5)
    ap.add_argument("--duration", type=float, default=130.0)
    args = ap.parse_args()
    conv, band, steps = [], [], []
    print("| seed | converged (s) | in turn | UAVs in 0.9-1.5 r | min UAV pair (m) | step (ms) |")
    print("|---|---|---|---|---|---|")
    for seed in range(1, args.seeds + 1):
        ov = [f"time_scale={args.time_scale}", f"duration_s={args.duration}", f"seed={seed}"]
        sc = load_scenario("heterogeneous", ov)
        with tempfile.TemporaryDirectory() as tmp:
            s, series, _ = asyncio.run(
                run_mavlink(sc, resolve_scenario_path("heterogeneous"), ov, Path(tmp))
            )
        t = np.asarray(series["t_s"])
        turn = (t >= 60) & (t <= 120)
        in_turn = float(np.asarray(series["converged"], dtype=bool)[turn].mean())
        r = sc.uav.airframe.v_min_m_s / sc.flocking.uav.omega_circle_rad_s
        d = np.asarray(series["uav_center_distance_each_m"], dtype=float) / r
        ok = (d >= 0.9) & (d <= 1.5)
        fr = []
        for j in range(d.shape[1]):
            k = int(np.argmax(ok[:, j]))
            fr.append(float(ok[k:, j].mean()) if ok[k, j] else 0.0)
        c = s["convergence_time_s"]
        conv.append(np.inf if c is None else c)
        band.append(min(fr))
        steps.append(s["control_step_ms_median"])
        pair = min(series["min_uav_pair_distance_m"])
        conv_txt = "never" if c is None else f"{c:.1f}"
        print(
            f"| {seed} | {conv_txt} | {in_turn:.0%} | {min(fr):.0%} (worst UAV) | {pair:.0f} | "
            f"{s['control_step_ms_median']:.1f} |",
            flush=True,
        )
    print(
        f"median convergence {np.median(conv):.1f} s over {args.seeds} seeds; worst UAV in band "
        f"{min(band):.0%}; control step {np.median(steps):.1f} ms median"
    )


if __name__ == "__main__":
    main()

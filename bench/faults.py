"""Hostile network over MAVLink: how the flocking mission degrades with loss and delay.

Every link and direction gets the same emulated loss and delay (the netem layer of
vehicles_sim: tau_gc, tau_cg, tau_ca, tau_ac of section 6.2.5), the paper scenario runs over
MAVLink at a modest time scale, and the steady-state metrics (last 30 s) are tabulated.

    python bench/faults.py [--loss 0,0.1,0.3] [--delay 0,1,2,3] [--duration 90] [--time-scale 3]
"""

from __future__ import annotations

import argparse
import asyncio
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.run import run_mavlink

KEYS = (
    ("convergence_time_s", "converged (s)"),
    ("mean_neighbor_distance_error_m", "neighbour err (m)"),
    ("velocity_mismatch_m_s", "vel mismatch (m/s)"),
    ("leader_following_error_m", "leader err (m)"),
    ("min_ugv_pair_distance_m", "min UGV pair (m)"),
    ("min_ugv_pair_distance_all_m", "min pair, whole run (m)"),
    ("ugv_components", "components"),
    ("uav_center_distance_m", "UAV-centre (m)"),
)


def _fmt(v: object) -> str:
    if v is None:
        return "not reached"
    if isinstance(v, float):
        return f"{v:.2f}"
    return str(v)


def main() -> None:
    """Run the grid and print a Markdown table."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--loss", default="0,0.1,0.3")
    ap.add_argument("--delay", default="0,1,2,3", help="seconds (the control period T is 1 s)")
    ap.add_argument("--duration", type=float, default=90.0)
    ap.add_argument("--time-scale", type=float, default=3.0)
    args = ap.parse_args()
    print("| loss | delay | " + " | ".join(label for _, label in KEYS) + " |")
    print("|" + "---|" * (2 + len(KEYS)))
    for loss in (float(x) for x in args.loss.split(",")):
        for delay in (float(x) for x in args.delay.split(",")):
            ov = [
                f"time_scale={args.time_scale}",
                f"duration_s={args.duration}",
                f"network.loss={loss}",
                f"network.delay_s={delay}",
            ]
            sc = load_scenario("heterogeneous", ov)
            with tempfile.TemporaryDirectory() as tmp:
                summary, _, _ = asyncio.run(
                    run_mavlink(sc, resolve_scenario_path("heterogeneous"), ov, Path(tmp))
                )
            row = [f"{loss:.0%}", f"{delay:g} s"] + [_fmt(summary.get(k)) for k, _ in KEYS]
            print("| " + " | ".join(row) + " |", flush=True)


if __name__ == "__main__":
    main()

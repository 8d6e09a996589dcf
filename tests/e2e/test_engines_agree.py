"""The direct and MAVLink engines agree on the paper scenario.

Same scenario, same seed (same spawn: both draw it with vehicles_sim.spawn.seeded), same
controller. They cannot agree sample for sample: over MAVLink the control center sees
telemetry at 10 Hz through TIMESYNC-estimated clocks, and its planner takes real time (the
plan for slot k goes out tens of milliseconds after k T, the direct engine's instantly), so
the transient differs by up to a few seconds. The steady state must agree: both converged,
one flock, the same lattice (neighbour error within 0.05 d), the same following, no pair
closer than 0.5 d, and the UAVs circling at the same radius (within 15 %).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.direct_flocking import run_direct_flocking
from gcs.engines.run import run_mavlink

pytestmark = [pytest.mark.anyio, pytest.mark.slow]


async def test_direct_and_mavlink_agree(tmp_path: Path) -> None:
    overrides = ["time_scale=2", "duration_s=60", "seed=1"]
    scenario = load_scenario("heterogeneous", overrides)
    d = run_direct_flocking(scenario, seed=1).summary
    m, _, _ = await run_mavlink(
        scenario, resolve_scenario_path("heterogeneous"), overrides, tmp_path
    )
    dm = scenario.flocking.d_m
    for s in (d, m):
        assert s["convergence_time_s"] is not None and s["convergence_time_s"] < 25.0
        assert s["ugv_components"] == 1
        assert s["mean_neighbor_distance_error_m"] <= 0.1 * dm
        assert s["velocity_mismatch_m_s"] <= 1.0
        assert s["leader_following_error_m"] <= 10.0
        assert s["min_ugv_pair_distance_m"] >= 0.5 * dm
    assert abs(d["convergence_time_s"] - m["convergence_time_s"]) <= 8.0
    assert (
        abs(d["mean_neighbor_distance_error_m"] - m["mean_neighbor_distance_error_m"]) <= 0.05 * dm
    )
    assert m["uav_center_distance_m"] == pytest.approx(d["uav_center_distance_m"], rel=0.15)
    assert m["min_uav_pair_distance_m"] >= 100.0 and d["min_uav_pair_distance_m"] >= 100.0

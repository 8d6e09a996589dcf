"""The paper scenario over MAVLink (flocking acceptance), and agreement with the direct engine.

One MAVLink run of section 6.2.4's scenario (130 s, including the 90-degree leader turn at
60-120 s; time_scale 2.5) is checked against the issue's numbers: converged through the turn;
UAVs circling at 0.9-1.5 r_circle >= 95 % of the time after settling, never below v_min, no
pair closer than 100 m. The issue's "within 15 s" is a median over seeds, measured by
bench/flocking_mavlink.py (README); one run on a loaded 2-core machine (fleet, control center
and planner processes share it) is allowed 20 s.

Agreement: same scenario, same seed (same spawn: both draw it with vehicles_sim.spawn.seeded),
same controller. They cannot agree sample for sample: over MAVLink the control center sees
telemetry at 10 Hz through TIMESYNC-estimated clocks and its planner takes real time (the plan
for slot k goes out tens of milliseconds after k T, the direct engine's instantly), so the
transient differs by a few seconds. The steady state must agree: the same lattice (neighbour
error within 0.05 d), the same following (within 2 m), one flock, and the UAVs circling at the
same radius (within 15 %).
"""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.direct_flocking import run_direct_flocking
from gcs.engines.run import run_mavlink

pytestmark = pytest.mark.slow

OVERRIDES = ["time_scale=2.5", "duration_s=130", "seed=1"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory):
    scenario = load_scenario("heterogeneous", OVERRIDES)
    out = tmp_path_factory.mktemp("mavlink")
    summary, series, _ = asyncio.run(
        run_mavlink(scenario, resolve_scenario_path("heterogeneous"), OVERRIDES, out)
    )
    direct = run_direct_flocking(scenario, seed=1)
    return scenario, (summary, series), (direct.summary, direct.series)


def test_paper_scenario_over_mavlink(runs) -> None:
    sc, (s, series), _ = runs
    assert s["convergence_time_s"] is not None and s["convergence_time_s"] <= 20.0
    t = np.asarray(series["t_s"])
    conv = np.asarray(series["converged"], dtype=bool)
    turn = (t >= 60.0) & (t <= 120.0)
    assert conv[turn].mean() >= 0.95  # converged through the 90-degree turn
    assert s["ugv_components"] == 1
    assert s["min_ugv_pair_distance_m"] >= 0.5 * sc.flocking.d_m
    r_circle = sc.uav.airframe.v_min_m_s / sc.flocking.uav.omega_circle_rad_s
    d = np.asarray(series["uav_center_distance_each_m"], dtype=float) / r_circle
    in_band = (d >= 0.9) & (d <= 1.5)
    for j in range(d.shape[1]):
        settled = int(np.argmax(in_band[:, j]))
        assert in_band[settled, j] and t[settled] <= 70.0, f"UAV {j} never settled"
        assert in_band[settled:, j].mean() >= 0.95, f"UAV {j} left the band"
    assert min(series["uav_speed_min_m_s"]) >= sc.uav.airframe.v_min_m_s - 1.0
    assert min(series["min_uav_pair_distance_m"]) >= 100.0


def test_direct_and_mavlink_agree(runs) -> None:
    sc, (m, _), (d, _) = runs
    dm = sc.flocking.d_m
    for s in (d, m):
        assert s["convergence_time_s"] is not None and s["ugv_components"] == 1
        assert s["mean_neighbor_distance_error_m"] <= 0.1 * dm
        assert s["min_ugv_pair_distance_m"] >= 0.5 * dm
    assert abs(d["convergence_time_s"] - m["convergence_time_s"]) <= 8.0
    assert (
        abs(d["mean_neighbor_distance_error_m"] - m["mean_neighbor_distance_error_m"]) <= 0.05 * dm
    )
    assert abs(d["leader_following_error_m"] - m["leader_following_error_m"]) <= 2.0
    assert m["uav_center_distance_m"] == pytest.approx(d["uav_center_distance_m"], rel=0.15)

"""The flocking mission in the direct engine: the issue's acceptance numbers.

Paper scenario (section 6.2.4, with a 90-degree leader turn at 60-120 s): converges within
15 s (median over seeds), stays converged through the turn, UAVs settle circling at 0.9-1.5
r_circle >= 95% of the time, never below v_min, no UAV pair closer than 100 m; N = 100
converges within 30 s; delay compensation keeps the flock converged where the uncompensated
controller does not. Safety is checked over the WHOLE run on the simulated truth at every
physics step (the separation monitor's keys): from the feasible spawn no UGV pair comes
inside 0.5 d, none touches, and no two UAVs lose separation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.engines.direct_flocking import run_direct_flocking
from gcs.engines.results import FLOCKING_SUMMARY_KEYS, read_results
from gcs.swarm.safety import SAFETY_SUMMARY_KEYS

UGV_ONLY = ["uav.count=0", 'uav.spawn={ kind = "random" }']


def assert_safe_whole_run(summary: dict, d_m: float) -> None:
    """No UGV pair inside 0.5 d at any physics step, no contact, no UAV separation loss."""
    assert summary["safety_ugv_min_distance_m"] >= 0.5 * d_m, summary["safety_ugv_min_t_s"]
    assert summary["min_ugv_pair_distance_all_m"] >= 0.5 * d_m
    assert summary["safety_ugv_violations"] == 0 and summary["safety_ugv_violation_s"] == 0.0
    assert summary["safety_ugv_contacts"] == 0
    assert summary["safety_uav_losses"] == 0


@pytest.fixture(scope="module")
def paper_run():
    sc = load_scenario("heterogeneous")
    return sc, run_direct_flocking(sc, seed=1, duration_s=130.0)  # the turn is 60-120 s


def test_paper_scenario_converges_and_stays_converged_through_the_turn(paper_run) -> None:
    sc, run = paper_run
    s = run.summary
    assert set(s) == {*FLOCKING_SUMMARY_KEYS, *SAFETY_SUMMARY_KEYS}
    assert s["safety_samples"] == round(130.0 * sc.sim.physics_hz) + 1  # every physics step
    assert_safe_whole_run(s, sc.flocking.d_m)
    assert s["convergence_time_s"] is not None and s["convergence_time_s"] <= 15.0
    t = np.array(run.series["t_s"])
    conv = np.array(run.series["converged"])
    after = t >= s["convergence_time_s"]
    assert conv[after].all()  # includes the whole 90-degree turn (60-120 s)
    turn = (t >= 60.0) & (t <= 120.0)
    assert conv[turn].all()
    assert s["min_ugv_pair_distance_m"] >= 0.5 * sc.flocking.d_m
    assert s["ugv_components"] == 1


def test_paper_scenario_uavs_circle_over_the_ugvs(paper_run) -> None:
    sc, run = paper_run
    r_circle = sc.uav.airframe.v_min_m_s / sc.flocking.uav.omega_circle_rad_s
    t = np.array(run.series["t_s"])
    d = np.array(run.series["uav_center_distance_each_m"]) / r_circle
    in_band = (d >= 0.9) & (d <= 1.5)
    for j in range(d.shape[1]):
        settled = int(np.argmax(in_band[:, j]))
        assert in_band[settled, j], f"UAV {j} never reached the circle"
        assert t[settled] <= 60.0
        assert in_band[settled:, j].mean() >= 0.95, f"UAV {j} left the band"
    assert min(run.series["uav_speed_min_m_s"]) >= sc.uav.airframe.v_min_m_s - 1e-9
    assert min(run.series["min_uav_pair_distance_m"]) >= 100.0


def test_results_json_round_trip(paper_run, tmp_path) -> None:
    sc, run = paper_run
    doc = read_results(run.write(tmp_path))
    assert doc["engine"] == "direct" and doc["scenario"] == sc.name and doc["seed"] == 1
    assert doc["summary"]["convergence_time_s"] == pytest.approx(run.summary["convergence_time_s"])
    assert len(doc["series"]["tracks"]["ugv_pos_ne_m"]) == len(doc["series"]["tracks"]["t_s"])


def test_deterministic_for_a_seed() -> None:
    sc = load_scenario("heterogeneous", ["network.delay_s=0.5", "network.delay_mode=random"])
    a = run_direct_flocking(sc, seed=3, duration_s=12.0)
    b = run_direct_flocking(sc, seed=3, duration_s=12.0)
    c = run_direct_flocking(sc, seed=4, duration_s=12.0)
    for key in ("neighbor_error_mean_m", "velocity_mismatch_m_s", "uav_center_distance_m"):
        assert a.series[key] == b.series[key]
    assert a.series["tracks"] == b.series["tracks"]
    assert a.series["tracks"]["ugv_pos_ne_m"][0] != c.series["tracks"]["ugv_pos_ne_m"][0]


def test_paper_scenario_median_convergence_within_15_s() -> None:
    sc = load_scenario("heterogeneous", UGV_ONLY)
    times = []
    for seed in range(7):
        s = run_direct_flocking(sc, seed=seed, duration_s=40.0).summary
        assert_safe_whole_run(s, sc.flocking.d_m)
        t = s["convergence_time_s"]
        times.append(math.inf if t is None else t)
    assert np.median(times) <= 15.0, times


def test_the_tight_spawn_is_what_the_monitor_flags() -> None:
    """tight_spawn.toml starts pairs the rovers cannot keep apart: the whole-run keys show
    it while the steady-state ones do not (the reason both are reported)."""
    sc = load_scenario("tight_spawn", UGV_ONLY)
    worst = min(
        run_direct_flocking(sc, seed=seed, duration_s=20.0).summary["safety_ugv_min_distance_m"]
        for seed in range(4)
    )
    assert worst < 0.5 * sc.flocking.d_m


def test_hundred_ugvs_converge_within_30_s_without_close_pairs() -> None:
    radius = 40.0 * math.sqrt(100 / 10)  # the paper's density
    sc = load_scenario(
        "heterogeneous", [*UGV_ONLY, "ugv.count=100", f"ugv.spawn.radius_m={radius}"]
    )
    run = run_direct_flocking(sc, seed=0, duration_s=45.0)
    ct = run.summary["convergence_time_s"]
    assert ct is not None and ct <= 30.0
    t = np.array(run.series["t_s"])
    dmin = np.array(run.series["min_ugv_pair_distance_m"])
    assert dmin[t >= ct].min() >= 0.5 * sc.flocking.d_m
    assert_safe_whole_run(run.summary, sc.flocking.d_m)


def test_delay_compensation_keeps_the_flock_converged() -> None:
    on = load_scenario("heterogeneous", [*UGV_ONLY, "network.delay_s=2.0"])
    off = load_scenario(
        "heterogeneous", [*UGV_ONLY, "network.delay_s=2.0", "flocking.delay_compensation=false"]
    )
    r_on = run_direct_flocking(on, seed=0, duration_s=70.0)
    r_off = run_direct_flocking(off, seed=0, duration_s=70.0)
    assert r_on.summary["convergence_time_s"] is not None
    assert r_on.summary["mean_neighbor_distance_error_m"] <= 0.1 * on.flocking.d_m
    assert r_off.summary["convergence_time_s"] is None
    assert r_off.summary["mean_neighbor_distance_error_m"] > 0.1 * on.flocking.d_m

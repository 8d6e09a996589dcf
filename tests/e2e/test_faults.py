"""Faults over MAVLink: a rover dies mid-mission and comes back; a hostile network.

The flock must re-form around the rest and the UAVs re-centre while the rover is gone, and
the rover must rejoin when it returns. With loss and delay on every link the mission still
completes and stays safe (no collision, one flock).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gcs.config import load_scenario
from gcs.config.loader import resolve_scenario_path
from gcs.engines.run import run_mavlink
from gcs.swarm.search.controller import searchable_cells
from tests.e2e import X40

pytestmark = [pytest.mark.anyio, pytest.mark.slow]

TS = 3.0


async def _run(name: str, overrides: list[str], tmp_path: Path) -> tuple[dict, dict, dict]:
    """The scenario over MAVLink with these overrides: (summary, series, extra)."""
    scenario = load_scenario(name, overrides)
    return await run_mavlink(scenario, resolve_scenario_path(name), overrides, tmp_path)


def _went_and_came_back(extra: dict, vehicle: str) -> None:
    events = extra["mavlink"]["events"]
    mine = [e for e in events if e["vehicle"] == vehicle]
    assert any(e["kind"] == "lost" for e in mine) and any(e["kind"] == "found" for e in mine), mine


async def test_rover_dies_flock_reforms_and_it_rejoins(tmp_path: Path) -> None:
    overrides = [
        f"time_scale={TS}",
        "duration_s=170",
        'faults=[{kind="vehicle_down", vehicle_kind="ugv", index=3, '
        "start_s=35.0, duration_s=30.0}]",
    ]
    summary, series, extra = await _run("heterogeneous", overrides, tmp_path)
    _went_and_came_back(extra, "0-104")
    scenario = load_scenario("heterogeneous", overrides)
    t = np.asarray(series["t_s"])
    comps = np.asarray(series["ugv_components"], dtype=float)
    tracks = series["tracks"]
    # fault times are simulator time; find the outage in mission time from who was tracked
    n_ugv = np.array([len(p) for p in tracks["ugv_pos_ne_m"]])
    tt = np.asarray(tracks["t_s"])
    out = tt[n_ugv == 9]
    assert len(out) > 20, "the dead rover was never dropped from the flock"
    # while it is gone the other nine are one flock (the last 10 s of the outage)
    gone = (t >= out.max() - 10.0) & (t <= out.max())
    assert gone.any() and np.all(comps[gone] == 1)
    # it came back 750 m behind (the flock kept going at 25 m/s) and caught up: at the end all
    # ten are one flock again, with no collision at any time
    assert summary["ugv_components"] == 1
    assert summary["min_ugv_pair_distance_m"] > 0.5 * scenario.flocking.d_m
    last = np.asarray(tracks["ugv_pos_ne_m"][-1])
    assert len(last) == 10
    assert np.linalg.norm(last - last.mean(axis=0), axis=1).max() < 4 * scenario.flocking.d_m


async def test_lossy_delayed_network_mission_completes(tmp_path: Path) -> None:
    """30 % loss and 3 control periods of delay on every link and direction: the worst case
    the issue names. The mission must complete with the fleet safe; how much the flocking
    degrades is measured by bench/faults.py (README table), not asserted here."""
    overrides = [f"time_scale={TS}", "duration_s=90", "network.loss=0.3", "network.delay_s=3.0"]
    summary, _series, extra = await _run("heterogeneous", overrides, tmp_path)
    assert extra["mavlink"]["vehicles"] == 16
    assert summary["min_uav_pair_distance_m"] > 100.0
    # no contact in the steady state (rovers are ~2 m long); the lattice degrades and the
    # transient comes closer: see bench/faults.py ("min pair, whole run")
    assert summary["min_ugv_pair_distance_m"] > 1.0
    # the UAVs' Smith predictor keeps their orbit over the group at ~1.3 r_circle through a
    # 6 s round trip (guided from the stale states it widened to 2.5 r_circle)
    sc = load_scenario("heterogeneous", overrides)
    assert sc.flocking is not None
    r_circle = sc.uav.airframe.v_min_m_s / sc.flocking.uav.omega_circle_rad_s
    assert summary["uav_center_distance_m"] < 1.6 * r_circle


async def test_search_uav_dies_the_rest_replan_and_it_rejoins(tmp_path: Path) -> None:
    """A UAV dies mid-search; the other three re-partition the area and keep
    searching; when it returns it is planned for again and flies its share."""
    overrides = [
        *X40,
        "duration_s=2400",
        'faults=[{kind="vehicle_down", vehicle_kind="uav", index=1, '
        "start_s=600.0, duration_s=900.0}]",
    ]
    summary, series, extra = await _run("search", overrides, tmp_path)
    dead = "0-2"  # index 1 of the UAVs in sysid order (sysid_base 1)
    _went_and_came_back(extra, dead)
    tracks = series["tracks"]
    tt = np.asarray(tracks["t_s"])
    planned = [sorted(p) for p in tracks["planned"]]
    everyone = sorted({i for p in planned for i in p})
    assert len(everyone) == 4 and 2 in everyone
    three = np.array([len(p) == 3 and 2 not in p for p in planned])
    assert three.sum() >= 10, "the search never re-planned without the dead UAV"
    t_out = tt[three]
    # the others kept searching through the outage: coverage grew by at least half what
    # three UAVs' swaths could add (0.6 km^2/s) over that time
    t = np.asarray(series["t_s"])
    cov = np.asarray(series["coverage_fraction"])
    a, b = np.searchsorted(t, t_out.min()), np.searchsorted(t, t_out.max())
    sc = load_scenario("search")
    assert sc.world is not None
    cells = int(
        searchable_cells(sc.world.area, sc.world.threats, sc.uav.airframe.cruise_alt_m).sum()
    )
    gained_km2 = (cov[b] - cov[a]) * cells * (sc.world.area.cell_size_m / 1000.0) ** 2
    # (new ground only: a third of the three swaths' 0.6 km^2/s is plenty)
    assert gained_km2 > 0.3 * 0.6 * (t[b] - t[a]), (gained_km2, t[b] - t[a])
    # back: planned for again, and flying its plans (not loitering: > 5 km from where it
    # reappeared within the rest of the mission)
    back = np.flatnonzero([len(p) == 4 for p in planned] & (tt > t_out.max()))
    assert len(back) >= 5, "the UAV was never planned for again"
    k = tracks["uav_ids"].index(dead)
    pos = np.array([tracks["uav_pos_ned_m"][i][k] for i in back], dtype=float)
    assert np.isfinite(pos).all()
    assert np.linalg.norm(pos[:, :2] - pos[0, :2], axis=1).max() > 5000.0
    assert summary["threat_violations"] == 0

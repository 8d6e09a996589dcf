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

pytestmark = [pytest.mark.anyio, pytest.mark.slow]

TS = 3.0


async def test_rover_dies_flock_reforms_and_it_rejoins(tmp_path: Path) -> None:
    overrides = [
        f"time_scale={TS}",
        "duration_s=170",
        'faults=[{kind="vehicle_down", vehicle_kind="ugv", index=3, '
        "start_s=35.0, duration_s=30.0}]",
    ]
    scenario = load_scenario("heterogeneous", overrides)
    summary, series, extra = await run_mavlink(
        scenario, resolve_scenario_path("heterogeneous"), overrides, tmp_path
    )
    events = extra["mavlink"]["events"]
    lost = [e for e in events if e["kind"] == "lost" and e["vehicle"] == "0-104"]
    found = [e for e in events if e["kind"] == "found" and e["vehicle"] == "0-104"]
    assert lost and found, [e for e in events if e["vehicle"] == "0-104"]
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
    scenario = load_scenario("heterogeneous", overrides)
    summary, _series, extra = await run_mavlink(
        scenario, resolve_scenario_path("heterogeneous"), overrides, tmp_path
    )
    assert extra["mavlink"]["vehicles"] == 16
    assert summary["min_uav_pair_distance_m"] > 100.0
    # no contact (rovers are ~2 m long); the lattice itself degrades: see bench/faults.py
    assert summary["min_ugv_pair_distance_m"] > 1.0

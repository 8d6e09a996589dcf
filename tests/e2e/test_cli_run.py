"""`swarmgcs run ... --engine mavlink` on both paper scenarios, through the command line.

The results files (results.json with its summary keys, PNG figures).
The search of section 6.3.3 over MAVLink finds all five targets of Table 6.2 with no
threat-zone violation, and its coverage never beats physics (4 UAVs x 2 km swath x 0.1 km/s
= 0.8 km^2/s). Time-scaled at 40: every timeout is simulated time, so the offboard, GCS-loss
and liveness timeouts are raised to a few hundred milliseconds of wall clock (at x40 the
defaults are 12-125 ms, less than a loaded 2-core machine's scheduling hiccups).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from gcs.config import load_scenario
from gcs.engines.results import FLOCKING_SUMMARY_KEYS, SEARCH_SUMMARY_KEYS
from gcs.swarm.search.controller import searchable_cells
from tests.e2e import X40

pytestmark = pytest.mark.slow


def _run(scenario: str, out: Path, duration_s: float, sets: list[str]) -> dict:
    args = [sys.executable, "-m", "gcs.apps.cli", "run", scenario, "--engine", "mavlink"]
    args += ["--out", str(out), "--duration", str(duration_s)]
    for s in sets:
        args += ["--set", s]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    assert f"wrote {out / 'results.json'}" in proc.stdout
    return json.loads((out / "results.json").read_text())


def test_run_heterogeneous_over_mavlink(tmp_path: Path) -> None:
    doc = _run("heterogeneous", tmp_path, 40.0, ["time_scale=3", "seed=2"])
    assert doc["engine"] == "mavlink" and doc["scenario"] == "heterogeneous" and doc["seed"] == 2
    assert set(FLOCKING_SUMMARY_KEYS) <= set(doc["summary"])
    assert doc["summary"]["ugv_components"] == 1
    series = doc["series"]
    assert len(series["t_s"]) >= 35 and len(series["tracks"]["ugv_pos_ne_m"][-1]) == 10
    for png in ("flocking_traces.png", "flocking_metrics.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_run_search_over_mavlink_finds_all_targets_safely(tmp_path: Path) -> None:
    doc = _run("search", tmp_path, 3600.0, X40)
    s = doc["summary"]
    assert doc["engine"] == "mavlink" and set(SEARCH_SUMMARY_KEYS) <= set(s)
    assert s["targets_found"] == 5, s["target_first_detection_s"]
    assert all(v is not None for v in s["target_first_detection_s"].values())
    assert s["threat_violations"] == 0
    assert s["false_detections"] <= 2
    # coverage within the physical bound: swept area <= 0.8 km^2/s x t + the first footprints
    sc = load_scenario("search")
    cells = int(
        searchable_cells(sc.world.area, sc.world.threats, sc.uav.airframe.cruise_alt_m).sum()
    )
    cell_km2 = (sc.world.area.cell_size_m / 1000.0) ** 2
    first = 4 * math.pi * (sc.world.sensor.footprint_diameter_m / 2000.0) ** 2
    for t, cov in zip(doc["series"]["t_s"], doc["series"]["coverage_fraction"], strict=True):
        assert cov * cells * cell_km2 <= 1.02 * (0.8 * t + first) + cell_km2 * 40
    assert doc["series"]["coverage_fraction"][-1] > 0.6  # and it did search (95 %: README)
    for png in ("search_tracks.png", "search_metrics.png"):
        assert (tmp_path / png).stat().st_size > 10_000

"""`swarmgcs experiment` on the MAVLink engine: each run is a fleet process plus a control
center (with its planner process) inside a Dask worker, on ports the OS picks on 127.0.0.1;
the worker is not a daemon so the planner process may start. 2 seeds of a 15 s flocking
mission at time_scale 3 with a random, lossy downlink; then the report renders."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from gcs.apps.cli import main

pytestmark = pytest.mark.slow

DEFINITION = """
name = "tiny_mavlink"
scenario = "heterogeneous"
seeds = "evaluation"
runs = 2
engine = "mavlink"
workers = 1
keep_results = "all"
[overrides]
duration_s = 15.0
time_scale = 3.0
"uav.randomize.paper_seed" = 0
"network.tau_cg" = { delay_s = 1.0, delay_mode = "random", loss = 0.1 }
"""


def test_mavlink_sweep_runs_every_seed_and_reports(tmp_path: Path) -> None:
    spec = tmp_path / "def.toml"
    spec.write_text(DEFINITION, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["experiment", str(spec), "--out", str(out)]) == 0
    with (out / "runs.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [r["seed"] for r in rows] == ["1000000", "1000001"]
    for i in range(2):
        run = out / "runs" / f"c00-r{i:03d}"
        doc = json.loads((run / "results.json").read_text())
        assert doc["engine"] == "mavlink" and doc["seed"] == 1_000_000 + i
        assert doc["mavlink"]["vehicles"] == 16
        assert (run / "sim.log").is_file() and (run / "truth.jsonl").stat().st_size > 0
    manifest = json.loads((out / "experiment.json").read_text())
    assert manifest["engine"] == "mavlink" and manifest["cluster"]["workers"] == 1
    assert main(["report", str(out)]) == 0
    assert "mavlink" in (out / "report.html").read_text()

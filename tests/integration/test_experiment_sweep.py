"""`swarmgcs experiment` end to end on Dask distributed, 2 worker processes on 127.0.0.1.

One sweep lets the command start its own LocalCluster (the default path); the others go to a
cluster started here through --scheduler (the real-cluster path). 2 configurations x 2 seeds
of a shortened flocking scenario keep the module to about half a minute.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterator
from pathlib import Path

import pytest

from gcs.apps.cli import main
from gcs.config import load_scenario
from gcs.engines.run import run_direct
from gcs.experiments.metrics import is_timing_key
from gcs.experiments.stats import mean_ci
from gcs.experiments.worker import describe_error

SWEEP = [
    "heterogeneous",
    "--runs",
    "2",
    "--vary",
    "flocking.optimizer=gradient,apf",
    "--set",
    "duration_s=8",
]


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    """A separate 2-worker cluster, reached by address like a remote one."""
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The documented command with its own LocalCluster of 2 workers."""
    out = tmp_path_factory.mktemp("sweep_local")
    assert main(["experiment", *SWEEP, "--workers", "2", "--out", str(out)]) == 0
    return out


def test_sweep_writes_runs_summary_and_plot(local_sweep: Path) -> None:
    runs = _rows(local_sweep / "runs.csv")
    assert [(r["flocking.optimizer"], r["run"]) for r in runs] == [
        ("gradient", "0"),
        ("gradient", "1"),
        ("apf", "0"),
        ("apf", "1"),
    ]
    assert all(r["status"] == "ok" and r["error"] == "" for r in runs)
    assert runs[0]["seed"] == runs[2]["seed"] and runs[1]["seed"] == runs[3]["seed"]
    assert runs[0]["seed"] != runs[1]["seed"]
    for key in ("velocity_mismatch_m_s", "min_ugv_pair_distance_m", "control_step_ms_median"):
        assert all(math.isfinite(float(r[key])) for r in runs)
    # the two optimizers really ran: the same seeds, different flocks
    assert runs[0]["velocity_mismatch_m_s"] != runs[2]["velocity_mismatch_m_s"]

    summary = {(r["config"], r["metric"]): r for r in _rows(local_sweep / "summary.csv")}
    for config, idx in (("optimizer=gradient", (0, 1)), ("optimizer=apf", (2, 3))):
        row = summary[(config, "velocity_mismatch_m_s")]
        expect = mean_ci([float(runs[i]["velocity_mismatch_m_s"]) for i in idx])
        assert row["n"] == "2" and row["n_failed"] == "0"
        assert float(row["mean"]) == pytest.approx(expect.mean)
        assert float(row["ci_low"]) == pytest.approx(expect.ci_low)
        assert float(row["ci_high"]) == pytest.approx(expect.ci_high)
        reached = float(summary[(config, "convergence_time_s")]["reached"])
        assert reached == sum(runs[i]["convergence_time_s"] != "" for i in idx) / 2

    md = (local_sweep / "summary.md").read_text(encoding="utf-8")
    assert "| optimizer=gradient | 2/2 |" in md and "| optimizer=apf | 2/2 |" in md
    png = (local_sweep / "comparison.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000

    manifest = json.loads((local_sweep / "experiment.json").read_text(encoding="utf-8"))
    assert manifest["cluster"]["kind"] == "local" and manifest["cluster"]["workers"] == 2
    assert manifest["cluster"]["scheduler"].startswith("tcp://127.0.0.1:")
    assert len(manifest["runs"]) == 4
    assert len({r["worker"] for r in manifest["runs"]}) == 2, "both worker processes ran"


def test_same_command_on_another_cluster_gives_the_same_runs(
    local_sweep: Path, scheduler: str, tmp_path: Path
) -> None:
    assert main(["experiment", *SWEEP, "--scheduler", scheduler, "--out", str(tmp_path)]) == 0
    manifest = json.loads((tmp_path / "experiment.json").read_text(encoding="utf-8"))
    assert manifest["cluster"] == {"scheduler": scheduler, "kind": "remote", "workers": 2}

    def deterministic(path: Path) -> list[dict[str, str]]:
        return [{k: v for k, v in r.items() if not is_timing_key(k)} for r in _rows(path)]

    first, second = deterministic(local_sweep / "runs.csv"), deterministic(tmp_path / "runs.csv")
    assert first == second
    assert len(first[0]) > 10


def test_a_failing_run_is_recorded_and_the_sweep_finishes(scheduler: str, tmp_path: Path) -> None:
    # a flocking mission with no UGVs validates but cannot fly: that configuration's run raises
    # on the worker (an impossible spawn no longer gets that far: the scenario model refuses it)
    code = main(
        [
            "experiment",
            "heterogeneous",
            "--runs",
            "1",
            "--vary",
            "ugv.count=3,0",
            "--set",
            "duration_s=4",
            "--scheduler",
            scheduler,
            "--out",
            str(tmp_path),
            "--no-plots",
        ]
    )
    assert code == 1  # written, but some runs failed
    ok, bad = _rows(tmp_path / "runs.csv")
    assert ok["status"] == "ok" and ok["error"] == "" and ok["velocity_mismatch_m_s"] != ""
    assert bad["status"] == "error" and bad["ugv.count"] == "0"
    failing = load_scenario("heterogeneous", ["duration_s=4", "ugv.count=0"])
    with pytest.raises(ValueError) as raised:
        run_direct(failing.model_copy(update={"seed": int(bad["seed"])}))
    assert bad["error"] == describe_error(raised.value)  # the engine's own exception text
    assert bad["velocity_mismatch_m_s"] == ""
    summary = {(r["config"], r["metric"]): r for r in _rows(tmp_path / "summary.csv")}
    assert summary[("count=0", "velocity_mismatch_m_s")]["n_failed"] == "1"
    assert summary[("count=0", "velocity_mismatch_m_s")]["n"] == "0"
    assert "## Failed runs (1)" in (tmp_path / "summary.md").read_text(encoding="utf-8")
    assert not (tmp_path / "comparison.png").exists()


def test_bad_vary_value_is_exit_code_2_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "experiment",
            "heterogeneous",
            "--vary",
            "flocking.optimizer=pso,psoo",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "flocking.optimizer" in err and "psoo" in err
    assert not (tmp_path / "runs.csv").exists()

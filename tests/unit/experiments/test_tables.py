"""Sweep outputs from given run records: runs.csv order and values, summary.csv statistics,
summary.md cells, the comparison figure; and the worker's record of a failing run."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from gcs.engines.run import run_direct
from gcs.experiments.markdown import describe, markdown_summary
from gcs.experiments.plan import SweepPlan, plan_sweep
from gcs.experiments.plots import write_comparison_plot
from gcs.experiments.stats import mean_ci, summarize_sweep
from gcs.experiments.sweep import resolve_spec
from gcs.experiments.tables import write_runs_csv, write_summary_csv
from gcs.experiments.worker import RunRecord, describe_error, execute_run

T_975_DF2 = 4.302653  # Student t, two-sided 95%, 2 degrees of freedom


@pytest.fixture(scope="module")
def plan() -> SweepPlan:
    spec = resolve_spec(
        "heterogeneous", runs=3, vary=["flocking.optimizer=gradient,apf"], duration_s=5.0
    )
    return plan_sweep(spec)


def _records(plan: SweepPlan) -> list[RunRecord]:
    conv = {0: [10.0, None, 14.0], 1: [None, None, None]}
    out = []
    for t in plan.tasks:
        c, r = t.config_index, t.run_index
        metrics = {
            "convergence_time_s": conv[c][r],
            "velocity_mismatch_m_s": 1.0 + r + 10 * c,
            "ugv_components": 1 + c,
            "control_step_ms_median": 5.0 + r,
        }
        out.append(RunRecord(c, r, t.seed, metrics, "", 1.0, "w"))
    out[-1] = RunRecord(1, 2, plan.seeds[2], {}, "ValueError: boom (at x.py:1 in f)", 0.1, "w")
    return list(reversed(out))  # completion order must not matter


def _ok_rows(plan: SweepPlan, records: list[RunRecord]) -> list[list[dict]]:
    recs = sorted(records, key=lambda r: (r.config_index, r.run_index))
    return [
        [r.metrics for r in recs if r.ok and r.config_index == c.index] for c in plan.configurations
    ]


def test_runs_csv_sorted_with_config_seed_metrics_and_error(
    plan: SweepPlan, tmp_path: Path
) -> None:
    records = _records(plan)
    path = write_runs_csv(tmp_path / "runs.csv", plan, records)
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == [
        "config",
        "flocking.optimizer",
        "run",
        "seed",
        "split",
        "status",
        "convergence_time_s",
        "velocity_mismatch_m_s",
        "ugv_components",
        "control_step_ms_median",
        "error",
    ]
    assert [(r["flocking.optimizer"], r["run"]) for r in rows] == [
        (o, str(i)) for o in ("gradient", "apf") for i in range(3)
    ]
    assert [int(r["seed"]) for r in rows] == plan.seeds * 2
    assert rows[0]["config"] == "optimizer=gradient"
    assert {r["split"] for r in rows} == {"tuning"}
    assert rows[1]["convergence_time_s"] == ""  # not reached -> empty cell
    assert float(rows[2]["velocity_mismatch_m_s"]) == 3.0
    assert rows[5]["status"] == "error" and rows[5]["error"].startswith("ValueError: boom")
    assert rows[5]["velocity_mismatch_m_s"] == ""
    # same records, any order -> the same bytes
    again = write_runs_csv(tmp_path / "again.csv", plan, list(reversed(records)))
    assert again.read_bytes() == path.read_bytes()


def test_summary_csv_holds_t_intervals_and_fraction_reached(
    plan: SweepPlan, tmp_path: Path
) -> None:
    records = _records(plan)
    ok = _ok_rows(plan, records)
    summaries = summarize_sweep(ok, [3, 3])
    path = write_summary_csv(tmp_path / "summary.csv", plan, summaries)
    with path.open(newline="") as fh:
        rows = {(r["config"], r["metric"]): r for r in csv.DictReader(fh)}
    vel = rows[("optimizer=gradient", "velocity_mismatch_m_s")]
    # values 1, 2, 3: mean 2, s = 1, half = t(0.975, 2) / sqrt(3)
    assert float(vel["mean"]) == pytest.approx(2.0)
    assert float(vel["std"]) == pytest.approx(1.0)
    assert float(vel["ci_half_width"]) == pytest.approx(T_975_DF2 / math.sqrt(3), rel=1e-6)
    assert float(vel["ci_low"]) == pytest.approx(2.0 - T_975_DF2 / math.sqrt(3), rel=1e-6)
    assert (vel["n_runs"], vel["n_failed"], vel["n"], vel["reached"]) == ("3", "0", "3", "")
    conv = rows[("optimizer=gradient", "convergence_time_s")]
    assert float(conv["reached"]) == pytest.approx(2 / 3)
    assert float(conv["mean"]) == pytest.approx(12.0) and conv["n"] == "2"
    apf = rows[("optimizer=apf", "convergence_time_s")]
    assert (apf["n_failed"], apf["n"], apf["reached"], apf["mean"]) == ("1", "0", "0.0", "")
    apf_vel = rows[("optimizer=apf", "velocity_mismatch_m_s")]
    assert float(apf_vel["mean"]) == pytest.approx(mean_ci([11.0, 12.0]).mean)


def test_markdown_table_cells(plan: SweepPlan) -> None:
    records = _records(plan)
    summaries = summarize_sweep(_ok_rows(plan, records), [3, 3])
    by = {(s.config_index, s.metric): s for s in summaries}
    assert describe(by[(0, "velocity_mismatch_m_s")]) == f"2.00 ± {T_975_DF2 / math.sqrt(3):.2f}"
    assert describe(by[(0, "convergence_time_s")]).endswith("(2/3 reached)")
    assert describe(by[(1, "convergence_time_s")]) == "not reached (0/2)"
    md = markdown_summary(plan, summaries, records)
    assert "| configuration | runs ok | convergence_time_s |" in md
    assert "| optimizer=apf | 2/3 |" in md
    assert "## Failed runs (1)" in md and "ValueError: boom" in md
    assert "3 tuning seed(s) 1000-1002" in md and "`duration_s=5.0`" in md
    assert "Not evaluation seeds" in md


def test_comparison_plot_is_a_png(plan: SweepPlan, tmp_path: Path) -> None:
    records = _records(plan)
    ok = _ok_rows(plan, records)
    summaries = summarize_sweep(ok, [3, 3])
    path = write_comparison_plot(tmp_path / "comparison.png", plan, summaries, ok)
    assert path is not None and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000
    assert write_comparison_plot(tmp_path / "none.png", plan, [], [[], []]) is None


def test_a_failing_run_becomes_a_record_not_an_exception(plan: SweepPlan) -> None:
    # a flocking mission without UGVs validates but cannot run: the engine raises, the worker
    # records it (an impossible spawn no longer gets this far: the scenario model refuses it)
    bad = plan_sweep(resolve_spec("heterogeneous", runs=1, overrides=["ugv.count=0"]))
    rec = execute_run(bad.tasks[0])
    assert not rec.ok and rec.metrics == {}
    with pytest.raises(ValueError) as raised:
        run_direct(bad.tasks[0].scenario)
    assert rec.error == describe_error(raised.value)
    assert rec.error.startswith("ValueError: ") and ".py:" in rec.error
    assert rec.seed == bad.seeds[0] and rec.worker


def test_describe_error_is_one_line() -> None:
    try:
        raise RuntimeError("first line\nsecond line")
    except RuntimeError as exc:
        text = describe_error(exc)
    assert "\n" not in text
    assert text.startswith("RuntimeError: first line second line (at test_tables.py:")


def test_two_axes_plot_groups_by_the_first_key(tmp_path: Path) -> None:
    spec = resolve_spec(
        "heterogeneous",
        runs=4,
        vary=["network.delay_s=0.0,1.0,2.0,3.0", "flocking.delay_compensation=true,false"],
    )
    plan = plan_sweep(spec)
    records = []
    for t in plan.tasks:
        delay, comp = plan.configurations[t.config_index].values
        err = 2.0 + (0.5 if comp[1] else 3.0) * delay[1] + 0.3 * t.run_index
        conv = None if (not comp[1] and delay[1] >= 2.0) else 10.0 + t.run_index
        metrics = {"leader_following_error_m": err, "convergence_time_s": conv}
        records.append(RunRecord(t.config_index, t.run_index, t.seed, metrics))
    ok = _ok_rows(plan, records)
    summaries = summarize_sweep(ok, [4] * len(plan.configurations))
    path = write_comparison_plot(tmp_path / "grouped.png", plan, summaries, ok)
    assert path is not None and path.read_bytes()[:4] == b"\x89PNG"
    md = markdown_summary(plan, summaries, records)
    assert "| delay_s=3.0 delay_compensation=false | 4/4 | not reached (0/4) |" in md


def test_number_formatting() -> None:
    from gcs.experiments.markdown import fmt

    assert [fmt(v) for v in (0.0, 4.0, 12.0, 0.1234, 1.234, 12.34, 123.4, 2.5e-5)] == [
        "0",
        "4",
        "12",
        "0.123",
        "1.23",
        "12.3",
        "123",
        "2.5e-05",
    ]
    assert fmt(None) == "-" and fmt(float("nan")) == "-"
    assert fmt(4.0, 2) == "4.00"


def test_censored_cells_and_paired_table(plan: SweepPlan, tmp_path: Path) -> None:
    from gcs.experiments.sweep import analyse
    from gcs.experiments.tables import write_paired_csv

    spec = plan.spec.model_copy(update={"baseline": {"flocking.optimizer": "gradient"}})
    based = plan_sweep(spec)
    records = _records(based)
    summaries, diffs = analyse(based, records)
    by = {(s.config_index, s.metric): s for s in summaries}
    # gradient: 2 of 3 converged (10 s and 14 s), the third censored at the horizon
    cell = describe(by[(0, "convergence_time_s")])
    assert cell.startswith("2/3 [") and "median" in cell
    # apf: none converged, one run failed: 0 of all 3 runs, the median beyond the horizon
    assert describe(by[(1, "convergence_time_s")]).startswith("0/3 [0.00, 0.56], median > 5")
    # paired: apf minus gradient on the 2 seeds where both ran
    vel = next(d for d in diffs if d.metric == "velocity_mismatch_m_s")
    assert (vel.config_index, vel.baseline_index, vel.stats.n) == (1, 0, 2)
    assert vel.stats.mean == pytest.approx(10.0)
    md = markdown_summary(based, summaries, records, diffs)
    assert "## Paired differences against the baseline" in md
    assert "| optimizer=apf | optimizer=gradient | 2 |" in md
    rows = list(csv.DictReader(write_paired_csv(tmp_path / "p.csv", based, diffs).open()))
    assert {r["baseline"] for r in rows} == {"optimizer=gradient"}

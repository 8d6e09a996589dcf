"""Scenario loading: shipped scenarios validate; bad input names the file, field and value."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from gcs.config import ScenarioError, load_scenario
from gcs.config.loader import apply_overrides, available_scenarios, parse_override


@pytest.mark.parametrize("name", available_scenarios())
def test_shipped_scenarios_validate(name: str) -> None:
    s = load_scenario(name)
    assert s.name == name
    assert s.vehicle_count > 0


def test_heterogeneous_matches_section_6_2_4() -> None:
    s = load_scenario("heterogeneous")
    assert (s.uav.count, s.ugv.count) == (6, 10)
    f = s.flocking
    assert f is not None
    assert f.d_m == 15 and f.range_m == pytest.approx(18.0)
    assert (f.a, f.b, f.h, f.c1, f.c2) == (5, 5, 0.9, 1, 1)
    assert (f.horizon_s, f.period_s, f.control_horizon_s) == (3, 1, 1)
    assert (f.pso.particles, f.pso.iterations, f.pso.w_max, f.pso.w_min) == (20, 80, 1.2, 0.1)
    assert (f.pso.velocity_max, f.pso.c1, f.pso.c2) == (4, 0.5, 0.5)
    assert f.leader.start_ned_m == (1020, 1020) and f.leader.speed_m_s == 25
    a = s.uav.airframe
    assert a.weight_n == pytest.approx(14400 * 9.8)
    assert (a.v_min_m_s, a.v_max_m_s, a.load_factor_max, a.wing_area_m2) == (100, 200, 7, 30)


def test_override_parsing() -> None:
    assert parse_override("a.b=2.5") == (["a", "b"], 2.5)
    assert parse_override("search.planner=lawnmower") == (["search", "planner"], "lawnmower")
    assert parse_override('x="q"') == (["x"], "q")
    assert parse_override("v=[1, 2]") == (["v"], [1, 2])
    merged = apply_overrides({"a": {"b": 1}}, ["a.b=3", "c.d=true"])
    assert merged == {"a": {"b": 3}, "c": {"d": True}}


def test_override_applies_and_validates() -> None:
    s = load_scenario("heterogeneous", ["ugv.count=3", "network.delay_s=2.0"])
    assert s.ugv.count == 3
    assert s.network.impairment("cg").delay_s == 2.0


@pytest.mark.parametrize(
    ("override", "field", "value"),
    [
        ("ugv.count=-1", "ugv.count", -1),
        ("uav.airframe.wingspan=3", "uav.airframe.wingspan", 3),
        ('flocking.optimizer="bogus"', "flocking.optimizer", "bogus"),
        ("time_scale=0", "time_scale", 0),
        ("network.loss=1.5", "network.loss", 1.5),
    ],
)
def test_bad_values_name_field_and_value(override: str, field: str, value: object) -> None:
    with pytest.raises(ScenarioError) as err:
        load_scenario("heterogeneous", [override])
    assert err.value.field == field
    assert err.value.value == value
    assert "heterogeneous.toml" in str(err.value)


def test_bad_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nmission = "flocking"\n[ugv]\ncount = 3\nspeed_max_m_s = "fast"\n')
    with pytest.raises(ScenarioError) as err:
        load_scenario(bad)
    assert err.value.field == "ugv.speed_max_m_s"
    assert err.value.value == "fast"
    assert str(bad) in str(err.value)
    syntax = tmp_path / "syntax.toml"
    syntax.write_text("name = \n")
    with pytest.raises(ScenarioError, match="TOML syntax"):
        load_scenario(syntax)
    with pytest.raises(ScenarioError, match="no such scenario"):
        load_scenario("does-not-exist")


def test_cli_exit_code_2_and_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\n[uav]\ncount = "six"\n')
    proc = subprocess.run(
        [sys.executable, "-m", "gcs.apps.cli", "gcs", str(bad), "--listen", "127.0.0.1:0"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1
    assert "uav.count" in lines[0] and "'six'" in lines[0] and str(bad) in lines[0]


def test_safety_section_defaults_derive_and_validate() -> None:
    s = load_scenario("heterogeneous")
    assert s.ugv_safety_radius_m == pytest.approx(0.5 * s.flocking.d_m) == pytest.approx(7.5)
    assert (s.safety.ugv_contact_m, s.safety.uav_horizontal_sep_m) == (1.0, 150.0)
    assert s.safety.uav_vertical_sep_m == 100.0
    derived = load_scenario("scale", ["flocking.d_m=20"])  # no [safety] table: 0.5 d
    assert derived.ugv_safety_radius_m == pytest.approx(10.0)
    assert load_scenario("search").ugv_safety_radius_m == pytest.approx(7.5)
    for override, field in (
        ("safety.ugv_radius_m=20", "<root>"),  # >= d: a healthy lattice would be a loss
        ("safety.ugv_contact_m=9", "safety"),
        ("safety.uav_vertical_sep_m=-1", "safety.uav_vertical_sep_m"),
        ("safety.bogus=1", "safety.bogus"),
    ):
        with pytest.raises(ScenarioError) as err:
            load_scenario("heterogeneous", [override])
        assert err.value.field == field, override


def test_ablation_rows_are_expressible_by_set() -> None:
    for samples in (1, 2, 5):
        assert load_scenario("heterogeneous", [f"flocking.samples_per_step={samples}"]).flocking
    off = load_scenario(
        "heterogeneous",
        ["flocking.continuous_barrier=false", "flocking.follow_centroid_weight=0"],
    )
    assert off.flocking is not None and not off.flocking.continuous_barrier
    assert off.flocking.follow_centroid_weight == 0.0
    assert load_scenario("heterogeneous", ["flocking.barrier_weight=0"]).flocking


def test_an_overfull_spawn_fails_at_once_naming_the_fields() -> None:
    import time

    t0 = time.perf_counter()
    with pytest.raises(ScenarioError) as err:
        load_scenario("heterogeneous", ["ugv.count=1000"])
    assert time.perf_counter() - t0 < 1.0
    assert "spawn.radius_m = 40.0" in str(err.value) and "holds at most" in str(err.value)
    with pytest.raises(ScenarioError, match="braking_accel_m_s2"):
        load_scenario("heterogeneous", ["ugv.spawn.braking_accel_m_s2=20"])

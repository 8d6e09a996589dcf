"""Speeding a scenario up keeps every simulated timeout above a wall-clock floor."""

from __future__ import annotations

from pytest import approx

from gcs.apps.demo import demo_overrides, progress_line
from gcs.config import load_scenario
from gcs.config.timescale import WALL_FLOOR_S, wall_safe_overrides


def test_real_time_needs_no_override() -> None:
    assert wall_safe_overrides(load_scenario("heterogeneous"), 1.0) == []


def test_each_timeout_keeps_its_wall_floor() -> None:
    sc = load_scenario("search")
    out = dict(o.split("=") for o in wall_safe_overrides(sc, 12.0))
    assert float(out["sim.offboard_loss_s"]) == approx(WALL_FLOOR_S["sim.offboard_loss_s"] * 12)
    assert float(out["link.heartbeat_timeout_s"]) == approx(18.0)
    fast = load_scenario("search", [f"{k}={v}" for k, v in out.items()])
    assert wall_safe_overrides(fast, 12.0) == []  # applying them is a fixed point


def test_demo_uses_the_scenarios_time_scale_and_the_user_wins() -> None:
    ov = demo_overrides("search", [], None)
    assert ov[0] == "time_scale=12.0"
    assert load_scenario("search", ov).sim.offboard_loss_s == approx(0.4 * 12.0)
    ov = demo_overrides("search", ["sim.offboard_loss_s=7"], 2.0)
    sc = load_scenario("search", ov)
    assert sc.time_scale == 2.0 and sc.sim.offboard_loss_s == 7.0


def test_progress_line() -> None:
    line = progress_line(3600.0, 7200.0, 12.0, 300.0)
    assert line.startswith("[" + "#" * 15 + "-" * 15 + "]")
    assert "50 %" in line and "3600/7200 s" in line and "x12" in line and "~5.0 min left" in line
    assert "~10 s left" in progress_line(7080.0, 7200.0, 12.0, 590.0)

"""The dashboard on the cooperative search (section 6.3) with the real simulator: the map layer
as a heat map, threat zones, planned tracks, and true targets only when the operator asks."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest

from gcs.api.truth import TruthLogTail
from gcs.engines.fleet_process import FleetProcess
from tests.api.live import LiveGcs, wait_until
from tests.browser.test_dashboard import ARTIFACTS, _js, wait_js

pytestmark = pytest.mark.browser

TIME_SCALE = 20.0


@pytest.fixture(scope="module")
def search_gcs() -> Iterator[LiveGcs]:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    truth_path = ARTIFACTS / "browser_search_truth.jsonl"
    overrides = [f"time_scale={TIME_SCALE}"]
    with LiveGcs("search", overrides, viser=True, truth=TruthLogTail(truth_path)) as gcs:
        fleet = FleetProcess(
            "search",
            gcs.udp,
            time_scale=TIME_SCALE,
            log_path=ARTIFACTS / "browser_search_sim.log",
            extra_args=["--truth-log", str(truth_path)],
        ).start()
        try:
            wait_until(lambda: len(gcs.runtime.cc.store.records) == 4, 30.0, "4 UAVs")  # type: ignore[union-attr]
            yield gcs
        finally:
            fleet.stop()


@pytest.fixture
def page(browser) -> Iterator[object]:
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000})
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    yield pg
    ctx.close()
    assert not errors, f"JavaScript errors: {errors}"


S = "window.swarmgcs.state"
FIRST_OVERLAY = f"[...{S}.overlays.values()][0]"
FIRST_LIVE_OVERLAY = f"[...{S}.streamOverlays.values()][0]"
FIRST_METRICS = f"[...{S}.metrics.values()][0]"
STATE_IS = "document.querySelector('#mission-state').textContent === '{}'"


def test_search_map_layers_threats_and_truth(page, search_gcs: LiveGcs) -> None:
    page.goto(f"{search_gcs.base_url}/#token={search_gcs.token}")
    wait_js(page, "document.querySelectorAll('#vehicle-table tbody tr').length === 4")
    page.select_option("#scenario-select", "search")
    page.click("#create-mission")
    wait_js(page, STATE_IS.format("created"))
    # threat zones are prior information: drawn before the mission starts
    wait_js(page, f"{FIRST_OVERLAY} && {FIRST_OVERLAY}.threats.length === 3")
    page.click("#btn-start")
    wait_js(page, STATE_IS.format("running"), 15000)
    # the probability layer arrives and is drawn as a heat map; planned tracks appear
    wait_js(page, f"{S}.layer && {S}.layer.cells_x === 100 && {S}.layer.canvas", 60000)
    planned = f"{FIRST_LIVE_OVERLAY} && {FIRST_LIVE_OVERLAY}.planned"
    wait_js(page, f"{planned} && Object.keys({planned}).length === 4", 30000)
    assert "probability" in page.locator("#layer-range").inner_text()
    # the tracks grow as the UAVs fly
    wait_js(page, f"[...{S}.tracks.values()].every(t => t.points.length >= 5)", 40000)
    # truth only when asked (the checkbox is enabled because this runtime is a simulation)
    assert _js(page, f"{S}.truth.length") == 0
    assert page.locator("#show-truth").is_enabled()
    page.check("#show-truth")
    wait_js(page, f"{S}.truth.length === 5", 10000)
    assert _js(page, f"{S}.truth.map(t => t.id).sort()") == ["T1", "T2", "T3", "T4", "T5"]
    cov = f"{FIRST_METRICS} && {FIRST_METRICS}.series.coverage_fraction"
    wait_js(page, f"{cov} && {cov}.length > 2", 30000)
    time.sleep(1.0)
    page.screenshot(path=str(ARTIFACTS / "dashboard_search.png"))
    # another layer on request
    page.select_option("#layer-select", "certainty")
    wait_js(page, f"{S}.layer && {S}.layer.layer === 'certainty'", 10000)


def test_viser_shows_search_map_and_threats(page, search_gcs: LiveGcs) -> None:
    scene = search_gcs.faces.scene  # type: ignore[union-attr]
    wait_until(lambda: scene._map is not None, 30.0, "the map texture in the 3D view")
    assert scene.metres_per_unit == 500.0
    names = sorted(n.name for n in scene._threat_nodes if not n.name.endswith("_label"))
    assert names == ["/threats/Bw1", "/threats/Fd1", "/threats/M1"]
    page.goto(search_gcs.viser_url)
    page.wait_for_selector("canvas", timeout=30000)
    time.sleep(5.0)
    page.screenshot(path=str(ARTIFACTS / "viser_search.png"))

"""The dashboard and the 3D view in real headless Chromium, against a running GCS whose fleet is
the real simulator (`swarmgcs sim`, a separate process) — the paper's 6 UAVs + 10 UGVs.

Load the dashboard, see the vehicle table fill, create and start a mission with clicks, see the
map and the tracks update, check the stream keeps up (16 vehicles, 10 Hz), refuse an
unauthenticated POST, survive a GCS restart; screenshots go to tests/artifacts/.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from gcs.engines.fleet_process import FleetProcess
from tests.api.live import LiveGcs, wait_until

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"
TIME_SCALE = 2.0


@pytest.fixture(scope="module")
def sim_gcs() -> Iterator[LiveGcs]:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    overrides = [f"time_scale={TIME_SCALE}"]
    with LiveGcs("heterogeneous", overrides, viser=True) as gcs:
        fleet = FleetProcess(
            "heterogeneous", gcs.udp, time_scale=TIME_SCALE, log_path=ARTIFACTS / "browser_sim.log"
        ).start()
        try:
            wait_until(
                lambda: len(gcs.runtime.cc.store.records) == 16,  # type: ignore[union-attr]
                30.0,
                "the simulated fleet (16 vehicles)",
            )
            yield gcs
        finally:
            fleet.stop()


@pytest.fixture
def page(browser, sim_gcs: LiveGcs) -> Iterator[object]:
    ctx = browser.new_context(viewport={"width": 1500, "height": 1000})
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.errors = errors  # type: ignore[attr-defined]
    yield pg
    ctx.close()
    assert not errors, f"JavaScript errors: {errors}"


def _js(page, expr: str):
    return page.evaluate(f"() => {expr}")


def wait_js(page, expr: str, timeout: float = 10000) -> None:
    """Poll a JS expression until truthy. (page.wait_for_function evaluates strings inside the
    page, which the dashboard's Content-Security-Policy rightly forbids; evaluate() does not.)"""
    deadline = time.monotonic() + timeout / 1000.0
    while not page.evaluate(f"() => Boolean({expr})"):
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout / 1000:g} s waiting for: {expr}")
        time.sleep(0.1)


def test_dashboard_fleet_mission_map_tracks(page, sim_gcs: LiveGcs) -> None:
    page.goto(f"{sim_gcs.base_url}/#token={sim_gcs.token}")
    # the token moved from the URL into sessionStorage
    assert "token" not in page.url
    assert _js(page, "sessionStorage.getItem('swarmgcs-token')") == sim_gcs.token
    wait_js(page, "document.querySelectorAll('#vehicle-table tbody tr').length === 16")
    rows = page.locator("#vehicle-table tbody tr")
    first = [c.strip() for c in rows.nth(0).locator("td").all_inner_texts()]
    assert first[0] == "0-1" and first[1] == "uav" and first[5] == "connected"
    ugv = [c.strip() for c in page.locator('tr[data-vehicle="0-101"] td').all_inner_texts()]
    assert ugv[1] == "ugv" and ugv[4].endswith("%")
    page.wait_for_selector("#conn.up")
    viser = page.locator("#viser-link")
    assert viser.is_visible()
    assert viser.get_attribute("href") == f"http://127.0.0.1:{sim_gcs.viser_port}/"

    # create a mission from the scenario list, then start it, with clicks
    page.select_option("#scenario-select", "heterogeneous")
    page.click("#create-mission")
    wait_js(page, "document.querySelector('#mission-state').textContent === 'created'")
    assert page.locator("#btn-pause").is_disabled()
    page.click("#btn-start")
    wait_js(
        page, "document.querySelector('#mission-state').textContent === 'running'", timeout=15000
    )
    mission = sim_gcs.runtime.missions.active()  # type: ignore[union-attr]
    assert mission is not None and mission.record.kind == "flocking"

    # the map and the tracks update: leader overlay, tracks for all 16, frames drawn
    wait_js(
        page,
        "(() => { const s = window.swarmgcs.state;"
        " const o = [...s.streamOverlays.values()][0];"
        " return o && o.leader && s.tracks.size === 16"
        " && [...s.tracks.values()].every(t => t.points.length >= 3); })()",
        timeout=40000,
    )
    n_points = _js(page, "[...window.swarmgcs.state.tracks.values()][0].points.length")
    frames = _js(page, "window.swarmgcs.state.stats.frames")
    time.sleep(4.0)
    assert _js(page, "[...window.swarmgcs.state.tracks.values()][0].points.length") > n_points
    assert _js(page, "window.swarmgcs.state.stats.frames") > frames + 10
    # the stream keeps up with 16 vehicles at 10 Hz: ~10 msg/s, small lag, cheap handling
    stats = _js(page, "window.swarmgcs.state.stats")
    (ARTIFACTS / "dashboard_stream_stats.json").write_text(json.dumps(stats, indent=1))
    assert 6.0 <= stats["ratePerS"] <= 14.0, stats
    assert stats["lagMs"] < 500 and stats["handleMsMax"] < 50, stats
    assert _js(page, "window.swarmgcs.state.vehicles.size") == 16
    wait_js(
        page,
        "(() => { const m = window.swarmgcs.state.metrics; const x = [...m.values()][0];"
        " return x && x.series.velocity_mismatch_m_s && x.series.velocity_mismatch_m_s.length > 3;"
        " })()",
        timeout=20000,
    )
    time.sleep(1.0)
    page.screenshot(path=str(ARTIFACTS / "dashboard_flocking.png"))
    # zoom to the UGV flock and its virtual leader
    page.select_option("#view-select", "ugv")
    wait_js(page, "window.swarmgcs.state.view && window.swarmgcs.state.view.mode === 'ugv'")
    view = _js(page, "window.swarmgcs.state.view")
    assert max(view["n1"] - view["n0"], view["e1"] - view["e0"]) < 1500.0  # UGVs only, not UAVs
    time.sleep(1.0)
    page.screenshot(path=str(ARTIFACTS / "dashboard_flocking_ugv.png"))
    page.click("#btn-abort")
    wait_js(page, "document.querySelector('#mission-state').textContent === 'aborted'")


def test_unauthenticated_post_is_refused(page, sim_gcs: LiveGcs) -> None:
    page.goto(sim_gcs.base_url + "/")
    page.wait_for_selector("#conn.up")
    status = page.evaluate(
        """async () => (await fetch('api/v1/missions', {method: 'POST',
             headers: {'Content-Type': 'application/json'},
             body: JSON.stringify({scenario: 'heterogeneous'})})).status"""
    )
    assert status == 401
    n = len(sim_gcs.runtime.missions.list())  # type: ignore[union-attr]
    wait_js(page, "document.querySelector('#scenario-select').options.length > 0")
    page.click("#create-mission")
    page.wait_for_selector("#token-form:not([hidden])")
    assert "token" in page.locator("#message").inner_text()
    assert len(sim_gcs.runtime.missions.list()) == n  # type: ignore[union-attr]
    # typing the token in the form makes the same click work
    page.fill("#token-input", sim_gcs.token)
    page.click("#token-form button[type=submit]")
    page.click("#create-mission")
    wait_js(page, "document.querySelector('#mission-state').textContent === 'created'")
    assert len(sim_gcs.runtime.missions.list()) == n + 1  # type: ignore[union-attr]


def test_viser_view_renders_the_fleet(page, sim_gcs: LiveGcs) -> None:
    scene = sim_gcs.faces.scene  # type: ignore[union-attr]
    wait_until(lambda: scene._fleet_n.get("uav") == 6 and scene._fleet_n.get("ugv") == 10,
               10.0, "batched fleet nodes")  # fmt: skip
    assert {k.value for k in scene._fleet} == {"uav", "ugv"}  # one batched node per marker mesh
    page.goto(sim_gcs.viser_url)
    page.wait_for_selector("canvas", timeout=30000)
    time.sleep(5.0)  # software WebGL: let a few frames render
    shot = ARTIFACTS / "viser_heterogeneous.png"
    page.screenshot(path=str(shot))
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("RGB")).astype(float)
    assert img.std() > 10.0, "the 3D view rendered an empty canvas"


def test_dashboard_reconnects_after_gcs_restart(page, sim_gcs: LiveGcs) -> None:
    page.goto(f"{sim_gcs.base_url}/#token={sim_gcs.token}")
    wait_js(page, "document.querySelectorAll('#vehicle-table tbody tr').length === 16")
    sim_gcs.restart()  # a new control center on the same UDP and HTTP ports
    wait_js(page, "window.swarmgcs.state.stats.reconnects >= 1", timeout=15000)
    page.wait_for_selector("#conn.up", timeout=20000)
    wait_js(
        page, "document.querySelectorAll('#vehicle-table tbody tr').length === 16", timeout=20000
    )
    # the new GCS has no missions: the old mission list is gone from the page
    assert _js(page, "window.swarmgcs.state.missions.size") == 0
    assert page.locator("#mission-state").inner_text() == "no mission"

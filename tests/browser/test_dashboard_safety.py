"""The safety alert in real headless Chromium: the fleet of the deliberately tight spawn (rovers
6 m apart, inside the 7.5 m safety radius) makes the live closest-approach monitor raise alerts;
the dashboard shows the banner naming the pairs and draws them on the map, and the API and the
fleet events say the same."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

import httpx
import pytest

from gcs.engines.fleet_process import FleetProcess
from tests.api.live import LiveGcs, wait_until

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def tight() -> Iterator[LiveGcs]:
    with LiveGcs("tight_spawn", ["time_scale=1"]) as gcs:
        fleet = FleetProcess("tight_spawn", gcs.udp, overrides=["link.signing.enabled=false"])
        fleet.start()
        try:
            wait_until(lambda: len(gcs.runtime.cc.store.records) == 16, 30.0, "16 vehicles")  # type: ignore[union-attr]
            yield gcs
        finally:
            fleet.stop()


def _closest_ugv_pair_m(gcs: LiveGcs) -> float:
    rows = httpx.get(f"{gcs.base_url}/api/v1/vehicles").json()["vehicles"]
    pos = [v["pos_ned_m"] for v in rows if v["kind"] == "ugv" and v["pos_ned_m"]]
    return min(math.dist(a[:2], b[:2]) for a, b in itertools.combinations(pos, 2))


def test_the_banner_names_the_pairs_too_close(browser, tight: LiveGcs) -> None:
    assert _closest_ugv_pair_m(tight) < 7.5  # the premise: the tight spawn is inside the radius
    wait_until(
        lambda: httpx.get(f"{tight.base_url}/api/v1/safety").json()["alerts"], 10.0, "alerts"
    )
    alerts = httpx.get(f"{tight.base_url}/api/v1/safety").json()["alerts"]
    assert all(a["distance_m"] < 7.5 and a["kind"] == "ugv_radius" for a in alerts)
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(tight.base_url + "/")
        page.wait_for_selector("#safety-banner:not([hidden])", timeout=15000)
        title = page.inner_text("#safety-title")
        assert title.endswith("too close")
        items = page.locator("#safety-list li").all_inner_texts()
        assert items and all("UGV pair inside the safety radius" in t for t in items)
        shown = page.evaluate("() => window.swarmgcs.state.safetyAlerts.length")
        assert shown >= 1
    finally:
        ctx.close()
    assert not errors, errors
    events = tight.runtime.cc.store.events  # type: ignore[union-attr]
    assert any(e.kind == "safety" for e in events)

"""REST: map layers (JSON and PNG, cell by cell), tracks, detections, metrics, overlay, truth."""

from __future__ import annotations

import io
import math

import httpx
import numpy as np
import pytest
from PIL import Image

from gcs.views.colormap import colorize
from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until
from tests.api.programs import probability_grid

AREA = ["world.area.cells_x=20", "world.area.cells_y=10"]


@pytest.fixture(scope="module")
def started(grid_live: LiveGcs, grid_client: httpx.Client) -> str:
    """A running GridProgram mission with a three-vehicle peer fleet moving."""
    fleet = PeerFleet(grid_live, n_ugv=1, n_uav=2).__enter__()
    wait_until(lambda: len(grid_live.runtime.cc.store.records) == 3, 5.0, "fleet")  # type: ignore[union-attr]
    r = grid_client.post(
        "/api/v1/missions", json={"scenario": "search", "overrides": [*AREA, "duration_s=3600"]},
        headers=AUTH,
    )  # fmt: skip
    mid = r.json()["id"]
    assert grid_client.post(f"/api/v1/missions/{mid}/start", headers=AUTH).status_code == 200
    yield mid
    fleet.__exit__(None, None, None)


def test_map_before_start_is_404(grid_client: httpx.Client) -> None:
    body = {"scenario": "search", "overrides": AREA}
    mid = grid_client.post("/api/v1/missions", json=body, headers=AUTH).json()
    r = grid_client.get(f"/api/v1/missions/{mid['id']}/map")
    assert r.status_code == 404 and "available: none" in r.json()["detail"]


def test_map_json_cell_by_cell(grid_client: httpx.Client, started: str) -> None:
    d = grid_client.get(f"/api/v1/missions/{started}/map?layer=probability").json()
    assert (d["cells_x"], d["cells_y"], d["cell_size_m"]) == (20, 10, 500.0)
    expected = probability_grid(20, 10)
    assert np.allclose(np.array(d["values"]), expected, rtol=0, atol=5e-6)  # 6 significant digits
    assert d["min"] == 0.0 and d["max"] == 1.0
    # row i is north cell i: the value grows northwards
    assert d["values"][19][0] > d["values"][0][0]
    # a flat (1-D) layer is reshaped by the area; NaN cells are null; min/max ignore them
    h = grid_client.get(f"/api/v1/missions/{started}/map?layer=hormone").json()
    assert h["values"][0][0] is None and h["values"][0][1] == -1.0 and h["values"][5][9] == 7.0
    assert (h["min"], h["max"]) == (-2.0, 7.0)
    mission = grid_client.get(f"/api/v1/missions/{started}").json()
    assert mission["layers"] == ["certainty", "hormone", "probability"]


def test_map_png_north_up(grid_client: httpx.Client, started: str) -> None:
    r = grid_client.get(f"/api/v1/missions/{started}/map?layer=probability&format=png")
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    img = np.asarray(Image.open(io.BytesIO(r.content)).convert("RGB"))
    assert img.shape == (20, 10, 3)  # rows = north cells, columns = east cells
    grid = probability_grid(20, 10)
    want = colorize(grid)
    assert np.array_equal(img[0], want[19])  # top row of the image = northmost cells
    assert np.array_equal(img[19], want[0])
    big = grid_client.get(
        f"/api/v1/missions/{started}/map?layer=certainty&format=png&px_per_cell=4"
    )
    assert Image.open(io.BytesIO(big.content)).size == (40, 80)


def test_map_bad_queries(grid_client: httpx.Client, started: str) -> None:
    r = grid_client.get(f"/api/v1/missions/{started}/map?layer=elevation")
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "layer"]
    r = grid_client.get(f"/api/v1/missions/{started}/map?format=gif")
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "format"]
    r = grid_client.get(f"/api/v1/missions/{started}/map?format=png&px_per_cell=99")
    assert r.status_code == 422


def test_detections_sanitized(grid_client: httpx.Client, started: str) -> None:
    d = grid_client.get(f"/api/v1/missions/{started}/detections").json()["detections"]
    assert d == [
        {"id": "d1", "pos_ne_m": [1250.0, 2750.0], "t_s": 12.5,
         "confidence": pytest.approx(0.97), "vehicle": "0-1", "target_id": None, "cell": 42},
    ]  # fmt: skip


def test_metrics_nan_is_null_and_since(grid_client: httpx.Client, started: str) -> None:
    wait_until(
        lambda: len(grid_client.get(f"/api/v1/missions/{started}/metrics").json()["series"]
                    ["coverage_fraction"]) >= 3, 5.0, "3 s of series",
    )  # fmt: skip
    m = grid_client.get(f"/api/v1/missions/{started}/metrics").json()
    assert m["summary"] == {
        "coverage_fraction": {"1800": 0.25, "3600": None},
        "targets_found": 2,
        "path_length_m": None,
    }
    assert m["series"]["entropy"] == [[0.0, None], [1.0, 3.0]]
    cov = m["series"]["coverage_fraction"]
    assert cov[0] == [0.0, 0.0] and cov[2] == [2.0, 0.02]
    later = grid_client.get(f"/api/v1/missions/{started}/metrics?since_s=2").json()
    assert all(t >= 2 for t, _ in later["series"]["coverage_fraction"])
    assert later["series"]["entropy"] == []


def test_overlay_has_scenario_threats(grid_client: httpx.Client, started: str) -> None:
    o = grid_client.get(f"/api/v1/missions/{started}/overlay").json()
    assert {z["id"]: z["kind"] for z in o["threats"]} == {
        "M1": "mountain",
        "Bw1": "bad_weather",
        "Fd1": "no_fly",
    }
    m1 = next(z for z in o["threats"] if z["id"] == "M1")
    assert m1["height_m"] == 1800.0 and len(m1["polygon_ne_m"]) == 6
    assert o["area"] == {"cells_x": 20, "cells_y": 10, "cell_size_m": 500.0}
    assert o["leader"]["pos_ne_m"] == [100.0, 200.0]
    assert o["planned"] == {"0-1": [[0.0, 0.0], [500.0, 500.0]]}


def test_tracks_window_since_and_decimation(
    grid_live: LiveGcs, grid_client: httpx.Client, started: str
) -> None:
    url = f"/api/v1/missions/{started}/tracks"
    wait_until(
        lambda: (
            all(len(t["points"]) >= 4 for t in grid_client.get(url).json()["tracks"])
            and len(grid_client.get(url).json()["tracks"]) == 3
        ),
        8.0,
        "4 track points per vehicle",
    )
    d = grid_client.get(url).json()
    mission = grid_client.get(f"/api/v1/missions/{started}").json()
    assert d["since_s"] == mission["started_s"] and d["until_s"] is None
    kinds = {t["vehicle"]: t["kind"] for t in d["tracks"]}
    assert kinds == {"0-1": "uav", "0-2": "uav", "0-101": "ugv"}
    rover = next(t for t in d["tracks"] if t["vehicle"] == "0-101")
    for t, n, e, _ in rover["points"]:
        assert t >= mission["started_s"]
        assert math.hypot(n - 1000, e - 1000) == pytest.approx(30.0, abs=0.05)
    times = [p[0] for p in rover["points"]]
    assert times == sorted(times)
    cut = times[len(times) // 2]
    later = grid_client.get(f"{url}?since_s={cut}").json()
    assert all(p[0] >= cut for tr in later["tracks"] for p in tr["points"])
    few = grid_client.get(f"{url}?max_points=2").json()
    for tr in few["tracks"]:
        assert len(tr["points"]) <= 3 and tr["points"][-1][0] >= times[-1] - 1.0


def test_truth_only_with_a_source() -> None:
    targets = [{"id": "T1", "pos_ne_m": (8000.0, 45000.0), "motion": "static"}]
    with (
        LiveGcs("search", ["time_scale=10"], truth=lambda: targets) as gcs,
        httpx.Client(base_url=gcs.base_url) as c,
    ):
        assert c.get("/api/v1/health").json()["truth_available"] is True
        t = c.get("/api/v1/truth").json()
        assert t["targets"] == [{"id": "T1", "pos_ne_m": [8000.0, 45000.0], "motion": "static"}]


def test_no_truth_in_a_real_deployment(client: httpx.Client) -> None:
    r = client.get("/api/v1/truth")
    assert r.status_code == 404 and "not a simulation" in r.json()["detail"]


class _BrokenProgram:
    """A program whose data methods raise: the API answers 500 JSON and keeps serving."""

    def __init__(self, scenario, cc, seed) -> None:
        from tests.api.programs import GridProgram

        self._inner = GridProgram(scenario, cc, seed)
        self.kind = "search"

    def __getattr__(self, name):
        return getattr(self._inner, name)

    def metrics(self):
        raise ZeroDivisionError("broken metrics")

    def layers(self):
        raise RuntimeError("broken layers")


def test_a_failing_program_is_a_500_not_a_dead_connection() -> None:
    with (
        LiveGcs("search", ["time_scale=10"], program_factory=_BrokenProgram) as gcs,
        httpx.Client(base_url=gcs.base_url) as c,
    ):
        mid = c.post("/api/v1/missions", json={"scenario": "search"}, headers=AUTH).json()["id"]
        assert c.post(f"/api/v1/missions/{mid}/start", headers=AUTH).status_code == 200
        r = c.get(f"/api/v1/missions/{mid}/metrics")
        assert r.status_code == 500 and "ZeroDivisionError" in r.json()["detail"]
        # the same keep-alive connection keeps working; layers() failing means "no layers"
        assert c.get(f"/api/v1/missions/{mid}").json()["layers"] == []
        assert c.get(f"/api/v1/missions/{mid}/map").status_code == 404
        assert c.get("/api/v1/health").status_code == 200

"""Pure parts of the API: PNG encoder, colour map, NaN-safe serialization, token file, buffers."""

from __future__ import annotations

import asyncio
import io
import math
import os
import stat

import numpy as np
import pytest
from PIL import Image

from gcs.api.auth import TokenError, is_loopback, load_or_create_token
from gcs.api.png import encode_png
from gcs.api.serialize import latest_points, series_since
from gcs.api.stream import LatestBuffer, _Flow
from gcs.domain.jsonable import finite, jsonable
from gcs.views.colormap import VIRIDIS_ANCHORS, colorize, north_up, value_range


def test_png_round_trips_through_pillow() -> None:
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, size=(7, 13, 3), dtype=np.uint8)
    out = np.asarray(Image.open(io.BytesIO(encode_png(img))).convert("RGB"))
    assert np.array_equal(out, img)
    big = np.asarray(Image.open(io.BytesIO(encode_png(img, px_per_cell=3))).convert("RGB"))
    assert big.shape == (21, 39, 3)
    assert np.array_equal(big[::3, ::3], img) and np.array_equal(big[2::3, 2::3], img)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        encode_png(np.zeros((4, 4)))


def test_colormap_anchors_ends_nan_and_constant() -> None:
    lin = np.linspace(0.0, 1.0, len(VIRIDIS_ANCHORS))
    assert np.array_equal(colorize(lin), VIRIDIS_ANCHORS.astype(np.uint8))
    # midway between two anchors is their mean
    mid = colorize(np.array([0.0, 1 / 32, 1.0]))[1]
    assert np.allclose(mid, (VIRIDIS_ANCHORS[0] + VIRIDIS_ANCHORS[1]) / 2, atol=0.51)
    rgb = colorize(np.array([np.nan, 2.0, 4.0]))
    assert tuple(rgb[0]) == (40, 40, 40) and tuple(rgb[1]) == (68, 1, 84)
    assert tuple(rgb[2]) == (253, 231, 37)
    assert np.array_equal(colorize(np.full(3, 5.0)), np.tile(VIRIDIS_ANCHORS[0], (3, 1)))
    # explicit range clips
    assert tuple(colorize(np.array([-1.0, 9.0]), 0.0, 1.0)[1]) == (253, 231, 37)
    assert value_range([np.nan, np.inf]) is None and value_range([1, np.nan, 3]) == (1.0, 3.0)
    g = np.arange(6).reshape(3, 2)
    assert north_up(g)[0].tolist() == [4, 5]


def test_colormap_close_to_matplotlib_viridis() -> None:
    from matplotlib import colormaps

    u = np.linspace(0, 1, 101)
    ours = colorize(u).astype(float)
    theirs = colormaps["viridis"](u)[:, :3] * 255
    assert np.abs(ours - theirs).max() < 6  # 17 anchors, linear between them


def test_jsonable_unwraps_numpy_and_drops_non_finite() -> None:
    obj = {
        "a": np.float32(1.5),
        "b": [np.int64(3), np.nan, math.inf, None, True, np.bool_(False)],
        "c": np.array([[1.0, np.nan]]),
        "d": {1: "x"},
        "e": (np.float64(-0.0),),
        "f": object,
    }
    out = jsonable(obj)
    assert out["a"] == 1.5 and out["b"] == [3, None, None, None, True, False]
    assert out["c"] == [[1.0, None]] and out["d"] == {"1": "x"} and out["e"] == [-0.0]
    assert isinstance(out["f"], str)
    assert finite("nan") is None and finite("2.5") == 2.5 and finite(1.2345, 2) == 1.23


def test_series_since_and_latest() -> None:
    series = {
        "a": [[0, 1.0], [1, np.nan], [2, 3.0]],
        "b": [],
        "bad": [[None, 1.0], "junk", [5.0]],
        "c": np.array([[0.0, 2.0], [1.0, 4.0]]),
    }
    assert series_since(series)["a"] == [[0.0, 1.0], [1.0, None], [2.0, 3.0]]
    assert series_since(series, 1.0)["a"] == [[1.0, None], [2.0, 3.0]]
    assert series_since(series)["bad"] == []
    assert series_since(series)["c"] == [[0.0, 2.0], [1.0, 4.0]]
    assert latest_points(series) == {"a": [2.0, 3.0], "c": [1.0, 4.0]}


def test_token_file_created_0600_once(tmp_path) -> None:
    path = tmp_path / "sub" / "api.token"
    token, created = load_or_create_token(path)
    assert created and len(token) >= 32
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    again, created2 = load_or_create_token(path)
    assert again == token and not created2
    path.write_text("short\n")
    with pytest.raises(TokenError, match=">= 16 characters"):
        load_or_create_token(path)
    path.write_text("has a space in it but long\n")
    with pytest.raises(TokenError, match="printable ASCII"):
        load_or_create_token(path)


def test_is_loopback() -> None:
    assert is_loopback("127.0.0.1") and is_loopback("127.1.2.3") and is_loopback("::1")
    assert is_loopback("localhost") and is_loopback("[::1]")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.2")
    assert not is_loopback("example.com")


def test_latest_buffer_keeps_one_value_per_key() -> None:
    async def go() -> None:
        buf = LatestBuffer()
        for i in range(1000):
            buf.put(f"vehicle:{i % 16}", i)
        assert len(buf) == 16 and buf.coalesced == 1000 - 16
        items = await buf.take()
        assert items == {f"vehicle:{i % 16}": i for i in range(1000)}  # the last value of each key
        assert len(buf) == 0
        waiter = asyncio.ensure_future(buf.take())
        await asyncio.sleep(0.01)
        assert not waiter.done()
        buf.put("x", 1)
        assert await asyncio.wait_for(waiter, 1.0) == {"x": 1}

    asyncio.run(go())


def test_flow_window_credit() -> None:
    async def go() -> None:
        f = _Flow()
        assert f.credit.is_set()
        for _ in range(5):
            f.on_sent()
        assert f.credit.is_set()  # no window asked for: TCP backpressure only
        f.on_text('{"type": "flow", "window": 2}')
        f.on_sent()
        assert f.credit.is_set()
        f.on_sent()
        assert not f.credit.is_set()
        f.on_text('{"type": "ack", "seq": 6}')
        assert f.credit.is_set()
        f.on_text('{"type": "ack", "seq": 999}')  # cannot ack what was never sent
        assert f.acked == 7
        for junk in ("nope", "[]", '{"type": "ack", "seq": true}', '{"type": "flow", "window": 0}'):
            f.on_text(junk)
        assert f.window == 2 and f.acked == 7

    asyncio.run(go())


def test_truth_log_tail_reads_the_last_whole_line(tmp_path) -> None:
    import json

    from gcs.api.truth import TruthLogTail

    path = tmp_path / "truth.jsonl"
    tail = TruthLogTail(path)
    assert tail() == []  # no file yet
    rows = [
        {"header": True, "time_scale": 10.0, "target_ids": ["T1", "T2"]},
        {"t_s": 0.0, "uav_pos_ned_m": [], "targets_ne_m": [[1.0, 2.0], [3.0, 4.0]]},
        {"t_s": 1.0, "uav_pos_ned_m": [], "targets_ne_m": [[1.0, 2.0], [3.5, 4.0]]},
    ]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows) + '{"t_s": 2.0, "targ')
    assert tail() == [
        {"id": "T1", "pos_ne_m": [1.0, 2.0], "t_s": 1.0},
        {"id": "T2", "pos_ne_m": [3.5, 4.0], "t_s": 1.0},
    ]


def test_grid_json_rounds_and_nulls() -> None:
    import json

    from gcs.api.routes_mission_data import grid_json

    g = np.array([[0.123456789, np.nan], [-np.inf, 1e-9]])
    assert json.loads(grid_json(g)) == [[0.123457, None], [None, 0.0]]
    assert json.loads(grid_json(np.full((2, 2), np.nan))) == [[None, None], [None, None]]
    assert json.loads(grid_json(np.array([[1234.5678, 2.0]]))) == [[1234.57, 2.0]]
    assert json.loads(grid_json(np.zeros((1, 3)))) == [[0.0, 0.0, 0.0]]


def test_update_text_is_the_documented_message() -> None:
    import json

    from gcs.api.stream import update_text

    items = {"vehicle:0-1": json.dumps({"id": "0-1"}), "events": "[]"}
    msg = json.loads(update_text(7, 12.34567, 3, items))
    assert msg["type"] == "update" and msg["seq"] == 7 and msg["t_s"] == 12.346
    assert msg["coalesced"] == 3 and msg["items"] == {"vehicle:0-1": {"id": "0-1"}, "events": []}
    assert json.loads(update_text(1, 0.0, 0, {}))["items"] == {}


def test_read_truth_leaves_a_torn_last_line_for_the_next_read(tmp_path) -> None:
    from vehicles_sim.truth_log import read_truth

    path = tmp_path / "truth.jsonl"
    path.write_text('{"header": true, "period_s": 1.0}\n{"t_s": 1.0}\n{"t_s": 2.0, "uav_pos')
    header, rows = read_truth(path)
    assert header["period_s"] == 1.0 and [r["t_s"] for r in rows] == [1.0]
    path.write_text(path.read_text() + '_ned_m": []}\n')
    assert [r["t_s"] for r in read_truth(path)[1]] == [1.0, 2.0]

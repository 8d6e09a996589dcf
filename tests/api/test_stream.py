"""WebSocket stream: snapshot on connect, per-key latest state, bounded for a slow client."""

from __future__ import annotations

import json
import time

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until


def _updates(ws, n: int, timeout: float = 5.0) -> list[dict]:
    out = []
    while len(out) < n:
        msg = json.loads(ws.recv(timeout=timeout))
        if msg["type"] == "update":
            out.append(msg)
    return out


def test_hello_then_snapshot_of_every_vehicle(live: LiveGcs, fleet: PeerFleet) -> None:
    with connect(live.ws_url) as ws:
        hello = json.loads(ws.recv(timeout=5))
        assert hello["type"] == "hello" and hello["api"] == "v1"
        assert hello["truth_available"] is False and hello["stream_hz"] == 10.0
        first = _updates(ws, 1)[0]
        keys = set(first["items"])
        assert {"vehicle:0-1", "vehicle:0-101", "vehicle:0-102"} <= keys
        v = first["items"]["vehicle:0-101"]
        assert v["kind"] == "ugv" and v["link_state"] == "connected"
        assert first["sent_unix_ms"] == pytest.approx(time.time() * 1000, abs=5000)
        # later updates carry only what changed, newest state per key, in sequence
        later = _updates(ws, 5)
        seqs = [m["seq"] for m in later]
        assert seqs == sorted(seqs) and len(set(seqs)) == 5
        assert all(
            k.startswith(("vehicle:", "mission:", "events")) for m in later for k in m["items"]
        )


def test_mission_and_metrics_are_pushed(live: LiveGcs, fleet: PeerFleet, client: httpx.Client):
    body = {"scenario": "heterogeneous", "overrides": ["mission=none", "duration_s=3600"]}
    mid = client.post("/api/v1/missions", json=body, headers=AUTH).json()["id"]
    with connect(live.ws_url) as ws:
        ws.recv(timeout=5)
        client.post(f"/api/v1/missions/{mid}/start", headers=AUTH)
        seen: dict[str, dict] = {}
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and not (
            seen.get(f"mission:{mid}", {}).get("state") == "running" and f"metrics:{mid}" in seen
        ):
            for m in _updates(ws, 1):
                seen.update(m["items"])
        assert seen[f"mission:{mid}"]["state"] == "running"
        assert seen[f"metrics:{mid}"]["summary"] == {"vehicles": 3}
        client.post(f"/api/v1/missions/{mid}/abort", headers=AUTH)
        deadline = time.monotonic() + 5
        while seen[f"mission:{mid}"]["state"] != "aborted" and time.monotonic() < deadline:
            for m in _updates(ws, 1):
                seen.update(m["items"])
        assert seen[f"mission:{mid}"]["state"] == "aborted"


def test_slow_client_gets_newest_state_not_a_backlog() -> None:
    """16 vehicles at 10 Hz; a flow-controlled client (window 1) that stops acking for 3 s.
    The server keeps at most one pending payload per key for it (overwriting, not queueing),
    and the first update after the client acks again is current."""
    with LiveGcs("heterogeneous", ["time_scale=1"]) as gcs, PeerFleet(gcs, n_ugv=10, n_uav=6):
        wait_until(lambda: len(gcs.runtime.cc.store.records) == 16, 5.0, "16 peers")  # type: ignore[union-attr]
        with connect(gcs.ws_url, max_size=2**22) as ws:
            ws.recv(timeout=5)
            ws.send(json.dumps({"type": "flow", "window": 1}))
            for _ in range(3):
                m = _updates(ws, 1)[0]
                ws.send(json.dumps({"type": "ack", "seq": m["seq"]}))
            m = _updates(ws, 1)[0]  # not acked: the server must now hold back
            hub = gcs.faces.api.app.state.ctx.hub  # type: ignore[union-attr]
            (buf,) = hub.clients
            published0, coalesced0 = hub.published, buf.coalesced
            sizes = []
            t_end = time.monotonic() + 3.0
            while time.monotonic() < t_end:
                sizes.append(len(buf))
                time.sleep(0.05)
            n_keys = len(hub.last)
            assert max(sizes) <= n_keys, (max(sizes), n_keys)
            assert hub.published - published0 > 16 * 20  # ~16 vehicles x 10 Hz x 3 s produced
            assert buf.coalesced - coalesced0 > 16 * 15  # ... and overwritten, not queued
            with pytest.raises(TimeoutError):
                ws.recv(timeout=0.3)  # nothing was sent while the window was full
            resumed_at = gcs.runtime.cc.clock.now_s()  # type: ignore[union-attr]
            ws.send(json.dumps({"type": "ack", "seq": m["seq"]}))
            fresh = _updates(ws, 1)[0]
            assert fresh["seq"] == m["seq"] + 1
            assert fresh["t_s"] >= resumed_at - 0.01
            vehicles = [k for k in fresh["items"] if k.startswith("vehicle:")]
            assert len(vehicles) == 16  # every vehicle's newest state in one message
            age = max(fresh["t_s"] - v["last_heartbeat_s"] for v in
                      (fresh["items"][k] for k in vehicles))  # fmt: skip
            assert age < 1.0


def test_plain_client_without_flow_control_streams_at_the_hub_rate(live: LiveGcs, fleet) -> None:
    with connect(live.ws_url) as ws:
        ws.recv(timeout=5)
        t0 = time.monotonic()
        msgs = _updates(ws, 20)
        rate = len(msgs) / (time.monotonic() - t0)
        assert 5.0 < rate < 15.0  # ~10 Hz, not one message per telemetry packet


def test_foreign_origin_is_refused(live: LiveGcs) -> None:
    with pytest.raises(InvalidStatus) as err:
        connect(live.ws_url, origin="http://evil.example")  # type: ignore[arg-type]
    assert err.value.response.status_code == 403
    same = f"http://127.0.0.1:{live.http_port}"
    with connect(live.ws_url, origin=same) as ws:  # type: ignore[arg-type]
        assert json.loads(ws.recv(timeout=5))["type"] == "hello"


def test_client_garbage_and_huge_frames_do_not_hurt(live: LiveGcs, fleet: PeerFleet) -> None:
    with connect(live.ws_url, max_size=2**22) as ws:
        ws.recv(timeout=5)
        ws.send("not json at all")
        ws.send(b"\x00\xff" * 100)
        assert _updates(ws, 1)
    with connect(live.ws_url) as ws:
        ws.recv(timeout=5)
        try:
            ws.send("x" * 200_000)  # over the 64 kB limit: the server closes this socket
            for _ in range(50):
                ws.recv(timeout=2)
        except Exception:
            pass
    with connect(live.ws_url) as ws:  # and keeps serving everyone else
        assert json.loads(ws.recv(timeout=5))["type"] == "hello"

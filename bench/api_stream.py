"""Benchmark of the faces: stream cost and lag, REST latency, at dashboard-relevant fleet sizes.

Prints, for N simulated MAVLink peers (real UDP, 10 Hz telemetry) and C WebSocket clients
(flow-controlled like the dashboard): the hub's sampling time per tick (median / p99), the
update size, messages per second per client and the end-to-end lag (server stamp -> client
receive); then GET /vehicles and a 100 x 100 map layer (JSON and PNG) latency.

    python bench/api_stream.py [--vehicles 16 100 500] [--clients 3] [--seconds 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import threading
import time

import httpx
import numpy as np
from websockets.sync.client import connect

from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until
from tests.api.programs import grid_program


def _client(url: str, seconds: float, out: list[dict]) -> None:
    lags, sizes, n = [], [], 0
    with connect(url, max_size=2**24) as ws:
        ws.recv(timeout=5)
        ws.send(json.dumps({"type": "flow", "window": 2}))
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            raw = ws.recv(timeout=5)
            msg = json.loads(raw)
            ws.send(json.dumps({"type": "ack", "seq": msg["seq"]}))
            lags.append(time.time() * 1000.0 - msg["sent_unix_ms"])
            sizes.append(len(raw))
            n += 1
    out.append({"rate": n / seconds, "lag_ms": lags, "bytes": sizes})


def _pct(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs), q)) if xs else float("nan")


def run(n_vehicles: int, n_clients: int, seconds: float) -> None:
    n_uav = max(1, n_vehicles // 4)
    overrides = ["time_scale=1", "world.area.cells_x=100", "world.area.cells_y=100"]
    with (
        LiveGcs("search", overrides, program_factory=grid_program) as gcs,
        PeerFleet(gcs, n_ugv=n_vehicles - n_uav, n_uav=n_uav),
    ):
        wait_until(lambda: len(gcs.runtime.cc.store.records) == n_vehicles, 20.0, "fleet")  # type: ignore[union-attr]
        hub = gcs.faces.api.app.state.ctx.hub  # type: ignore[union-attr]
        poll_ms: list[float] = []
        real_poll = hub.poll

        def timed_poll(wall_s: float) -> None:
            t0 = time.perf_counter()
            real_poll(wall_s)
            poll_ms.append((time.perf_counter() - t0) * 1000.0)

        hub.poll = timed_poll
        results: list[dict] = []
        threads = [
            threading.Thread(target=_client, args=(gcs.ws_url, seconds, results))
            for _ in range(n_clients)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        lags = [x for r in results for x in r["lag_ms"]]
        sizes = [x for r in results for x in r["bytes"]]
        print(
            f"N={n_vehicles:4d} clients={n_clients}: hub poll median {_pct(poll_ms, 50):6.2f} ms "
            f"p99 {_pct(poll_ms, 99):6.2f} ms | {statistics.mean(r['rate'] for r in results):5.1f}"
            f" msg/s/client, update {statistics.median(sizes) / 1024:6.1f} kB | lag median "
            f"{_pct(lags, 50):5.1f} ms p99 {_pct(lags, 99):6.1f} ms"
        )
        with httpx.Client(base_url=gcs.base_url, timeout=30) as c:
            body = {"scenario": "search", "overrides": [*overrides[1:], "duration_s=100000"]}
            mid = c.post("/api/v1/missions", json=body, headers=AUTH).json()["id"]
            c.post(f"/api/v1/missions/{mid}/start", headers=AUTH)
            for label, url in (
                ("GET /vehicles", "/api/v1/vehicles"),
                ("map 100x100 JSON", f"/api/v1/missions/{mid}/map?layer=probability"),
                ("map 100x100 PNG", f"/api/v1/missions/{mid}/map?layer=probability&format=png"),
            ):
                times = []
                for _ in range(20):
                    t0 = time.perf_counter()
                    r = c.get(url)
                    times.append((time.perf_counter() - t0) * 1000.0)
                    assert r.status_code == 200, r.text
                print(
                    f"    {label:<17} median {_pct(times, 50):6.2f} ms  p99 {_pct(times, 99):6.2f}"
                    f" ms  {len(r.content) / 1024:7.1f} kB"
                )
            c.post(f"/api/v1/missions/{mid}/abort", headers=AUTH)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicles", type=int, nargs="+", default=[16, 100])
    p.add_argument("--clients", type=int, default=3)
    p.add_argument("--seconds", type=float, default=5.0)
    args = p.parse_args()
    for n in args.vehicles:
        run(n, args.clients, args.seconds)


if __name__ == "__main__":
    main()

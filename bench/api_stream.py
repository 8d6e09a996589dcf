"""Benchmark of the faces: stream cost and lag, REST latency, at dashboard-relevant fleet sizes.

The fleet is the real simulator (`swarmgcs sim`, its own process: 6 UAVs + N-6 UGVs of the
heterogeneous scenario, 10 Hz telemetry, mission "none") and the C WebSocket clients are
separate processes (flow-controlled like the dashboard), so the GCS process holds only the
control center and its faces. Prints the hub's sampling time per tick (median / p99), the
update size, messages per second per client and the end-to-end lag (server stamp -> client
receive); then GET /vehicles and 100 x 100 map layer (JSON, PNG) latency.

    PYTHONPATH=. python bench/api_stream.py [--vehicles 16 106 506] [--clients 3] [--seconds 5]
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import statistics
import time
from typing import Any

import httpx
import numpy as np
from websockets.sync.client import connect

from gcs.engines.fleet_process import FleetProcess
from tests.api.live import AUTH, LiveGcs, wait_until
from tests.api.programs import grid_program


def _client(url: str, seconds: float, out: Any) -> None:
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
    out.put({"rate": n / seconds, "lag_ms": lags, "bytes": sizes})


def _pct(xs: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(xs), q)) if xs else float("nan")


def run(n_vehicles: int, n_clients: int, seconds: float) -> None:
    n_ugv = n_vehicles - 6
    fleet_overrides = [
        "time_scale=1",
        "mission=none",
        f"ugv.count={n_ugv}",
        f"ugv.spawn.radius_m={max(40.0, 8.0 * math.sqrt(n_ugv))}",
    ]
    grid = ["world.area.cells_x=100", "world.area.cells_y=100"]
    with LiveGcs("search", ["time_scale=1", *grid], program_factory=grid_program) as gcs:
        fleet = FleetProcess("heterogeneous", gcs.udp, overrides=fleet_overrides).start()
        try:
            wait_until(lambda: len(gcs.runtime.cc.store.records) == n_vehicles, 60.0, "fleet")  # type: ignore[union-attr]
            time.sleep(2.0)  # telemetry rates configured
            _measure(gcs, n_vehicles, n_clients, seconds, grid)
        finally:
            fleet.stop()


def _measure(gcs: LiveGcs, n_vehicles: int, n_clients: int, seconds: float, grid: list) -> None:
    hub = gcs.faces.api.app.state.ctx.hub  # type: ignore[union-attr]
    poll_ms: list[float] = []
    real_poll = hub.poll

    def timed_poll(wall_s: float) -> None:
        t0 = time.perf_counter()
        real_poll(wall_s)
        poll_ms.append((time.perf_counter() - t0) * 1000.0)

    hub.poll = timed_poll
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    procs = [
        ctx.Process(target=_client, args=(gcs.ws_url, seconds, queue)) for _ in range(n_clients)
    ]
    for p in procs:
        p.start()
    results = [queue.get(timeout=seconds + 60) for _ in procs]
    for p in procs:
        p.join(10)
    lags = [x for r in results for x in r["lag_ms"]]
    sizes = [x for r in results for x in r["bytes"]]
    rate = statistics.mean(r["rate"] for r in results)
    print(
        f"N={n_vehicles:4d} clients={n_clients}: hub poll median {_pct(poll_ms, 50):6.2f} ms "
        f"p99 {_pct(poll_ms, 99):6.2f} ms | {rate:5.1f} msg/s/client, update "
        f"{statistics.median(sizes) / 1024:6.1f} kB | lag median {_pct(lags, 50):5.1f} ms "
        f"p99 {_pct(lags, 99):6.1f} ms",
        flush=True,
    )
    with httpx.Client(base_url=gcs.base_url, timeout=30) as c:
        body = {"scenario": "search", "overrides": [*grid, "duration_s=100000"]}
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
                r = c.get(url, headers={"Accept-Encoding": "gzip"})
                times.append((time.perf_counter() - t0) * 1000.0)
                assert r.status_code == 200, r.text
            wire = int(r.headers.get("content-length", len(r.content)))
            print(
                f"    {label:<17} median {_pct(times, 50):6.2f} ms  p99 {_pct(times, 99):6.2f}"
                f" ms  {len(r.content) / 1024:7.1f} kB ({wire / 1024:.1f} kB on the wire)",
                flush=True,
            )
        c.post(f"/api/v1/missions/{mid}/abort", headers=AUTH)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicles", type=int, nargs="+", default=[16, 106])
    p.add_argument("--clients", type=int, default=3)
    p.add_argument("--seconds", type=float, default=5.0)
    args = p.parse_args()
    for n in args.vehicles:
        run(n, args.clients, args.seconds)


if __name__ == "__main__":
    main()

"""How many telemetry messages per second the control center ingests without loss.

A sender process replays pre-packed telemetry (LOCAL_POSITION_NED, GLOBAL_POSITION_INT,
ATTITUDE, HEARTBEAT) from many vehicles, each with its own UDP socket and sysid, at a fixed
rate; the control center runs in its own process (its own core) through the full path: UDP
socket -> per-peer decode -> ingest table -> fleet store. A rate "holds" when at least 99.9%
of the messages sent are ingested. Used by bench/fleet.py; runnable alone.
"""

from __future__ import annotations

import asyncio
import multiprocessing as mp
import socket
import time
from dataclasses import dataclass

VEHICLES = 200


@dataclass(frozen=True)
class IngestResult:
    """One rate step."""

    rate_msg_s: float
    sent: int
    ingested: int
    cpu_s: float

    @property
    def loss(self) -> float:
        """Fraction of sent messages not ingested."""
        return 1.0 - self.ingested / self.sent if self.sent else 0.0

    @property
    def per_core_msg_s(self) -> float:
        """Messages per CPU-second of the control-center process (its one-core capacity)."""
        return self.ingested / self.cpu_s if self.cpu_s > 0 else 0.0


def _gcs_main(conn: mp.connection.Connection) -> None:
    from gcs.config import load_scenario
    from gcs.services.control_center import ControlCenter

    async def run() -> None:
        sc = load_scenario("heterogeneous", ["link.signing.enabled=false"])
        cc = ControlCenter(sc, listen=("127.0.0.1", 0))
        cc.telemetry_requests = []  # the sender does not answer commands; keep the path pure
        await cc.start()
        conn.send(cc.addresses[0][1])
        loop = asyncio.get_running_loop()
        while True:
            cmd = await loop.run_in_executor(None, conn.recv)
            if cmd == "count":
                conn.send((cc.peers[0].counters.messages, time.process_time()))
            elif cmd == "stop":
                break
        await cc.stop()

    asyncio.run(run())


def _frames(vehicles: int) -> tuple[list[socket.socket], list[list[bytes]]]:
    from gcs.link.codec import new_codec
    from gcs.link.dialect import swarmgcs as mav

    socks, frames = [], []
    for v in range(vehicles):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
        c = new_codec(1 + v % 250, 1)
        seq = []
        for k in range(30):
            t = 10_000 + k  # 1 ms apart: the replay wrap never looks like a reboot
            seq.append(bytes(mav.MAVLink_local_position_ned_message(t, v, k, -10, 1, 2, 0).pack(c)))
            seq.append(
                bytes(mav.MAVLink_global_position_int_message(t, 1, 2, 3, 4, 5, 6, 7, 8).pack(c))
            )
            seq.append(bytes(mav.MAVLink_attitude_message(t, 0.1, 0.2, 0.3, 0, 0, 0).pack(c)))
        frames.append(seq)
    return socks, frames


def _heartbeats(socks: list[socket.socket], port: int) -> None:
    from gcs.link.codec import new_codec
    from gcs.link.dialect import swarmgcs as mav

    for v, s in enumerate(socks):
        c = new_codec(1 + v % 250, 1)
        hb = mav.MAVLink_heartbeat_message(mav.MAV_TYPE_GROUND_ROVER, 12, 0, 0, 3, 3)
        s.sendto(bytes(hb.pack(c)), ("127.0.0.1", port))


def _send_at(socks, frames, port: int, rate: float, duration_s: float) -> int:
    addr = ("127.0.0.1", port)
    n_veh = len(socks)
    total = int(rate * duration_s)
    start = time.perf_counter()
    sent = 0
    batch = max(1, int(rate / 2000))  # pace in ~0.5 ms batches
    while sent < total:
        due = start + sent / rate
        now = time.perf_counter()
        if now < due:
            time.sleep(min(due - now, 0.001))
            continue
        for _ in range(batch):
            v = sent % n_veh
            seq = frames[v]
            socks[v].sendto(seq[(sent // n_veh) % len(seq)], addr)
            sent += 1
    return sent


def measure_ingest(
    rates: tuple[float, ...] = (20_000, 40_000, 50_000, 60_000, 80_000, 100_000),
    duration_s: float = 3.0,
    vehicles: int = VEHICLES,
) -> list[IngestResult]:
    """Loss at each rate (control center in a separate process)."""
    parent, child = mp.Pipe()
    proc = mp.get_context("spawn").Process(target=_gcs_main, args=(child,), daemon=True)
    proc.start()
    try:
        port = parent.recv()
        socks, frames = _frames(vehicles)
        _heartbeats(socks, port)
        time.sleep(0.5)
        results = []
        for rate in rates:
            parent.send("count")
            before, cpu0 = parent.recv()
            sent = _send_at(socks, frames, port, rate, duration_s)
            time.sleep(0.3)
            parent.send("count")
            after, cpu1 = parent.recv()
            results.append(IngestResult(rate, sent, after - before, cpu1 - cpu0))
        parent.send("stop")
        for s in socks:
            s.close()
        return results
    finally:
        proc.join(timeout=5)
        if proc.is_alive():
            proc.kill()


def max_lossless_rate(results: list[IngestResult], tolerance: float = 0.001) -> float:
    """Highest tested rate whose loss is within tolerance (0 if none)."""
    ok = [r.rate_msg_s for r in results if r.loss <= tolerance]
    return max(ok) if ok else 0.0


def main() -> None:
    """Print the table and the headline number."""
    results = measure_ingest()
    print(f"{'offered msg/s':>14} {'sent':>9} {'ingested':>9} {'loss':>8} {'msg/CPU-s':>10}")
    for r in results:
        print(
            f"{r.rate_msg_s:14,.0f} {r.sent:9d} {r.ingested:9d} {r.loss:8.2%} "
            f"{r.per_core_msg_s:10,.0f}"
        )
    best = max_lossless_rate(results)
    print(f"GCS ingests {best:,.0f} telemetry msg/s without loss (target >= 50,000)")


if __name__ == "__main__":
    main()

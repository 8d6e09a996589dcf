"""Fleet benchmark: vehicles one sim process holds in real time, and telemetry the GCS ingests.

Section 1 (vehicles): a fleet of N mixed vehicles (40 % fixed-wing UAVs loitering, 60 % rovers
driving) runs in one SimRunner at 50 Hz physics and 10 Hz telemetry, time_scale 1, sending to
a UDP sink. The headline is CPU time per physics step (process_time, so preemption by other
processes on a shared machine does not count): N fits one core in real time when a step,
telemetry and sends included, costs <= 90 % of the 20 ms period. A paced run (time_scale 1)
then confirms the largest fitting N: >= 99 % of the nominal step rate and its worst lag. The
frames are checked with our codec (every byte parses); packing is compared with pymavlink.
Section 2 (control center): bench/gcs_ingest.py, the control-center engineer's measurement.

    python bench/fleet.py [--sizes 250,500,1000,1500,2000] [--seconds 4] [--skip-gcs]
"""

from __future__ import annotations

import argparse
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gcs.config import scenario_from_dict
from gcs.config.scenario import Scenario
from gcs.link.codec import new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.base import RTL
from vehicles_sim.link.framing import VectorPacker
from vehicles_sim.runner import SimRunner


@dataclass(frozen=True)
class FleetResult:
    """One fleet size at time_scale 1."""

    vehicles: int
    seconds: float
    steps: int
    expected_steps: float
    late_steps: int
    max_lag_s: float
    cpu_fraction: float
    telemetry_msg_s: float
    datagrams_s: float

    @property
    def holds(self) -> bool:
        """Real time: no cumulative drift, headroom on one core, bounded lag."""
        return (
            self.steps >= 0.99 * self.expected_steps
            and self.cpu_fraction < 0.9
            and self.max_lag_s < 0.25
        )


def fleet_scenario(n: int, uav_fraction: float = 0.4) -> Scenario:
    """N vehicles on grids: UAVs airborne (loitering), rovers at rest (the bench drives them)."""
    n_uav = round(n * uav_fraction)
    return scenario_from_dict(
        {
            "name": f"bench-{n}",
            "sim": {"physics_hz": 50.0, "telemetry_hz": 10.0},
            "uav": {
                "count": n_uav,
                "sysid_base": 1,
                "spawn": {
                    "kind": "grid",
                    "spacing_m": 1500.0,
                    "speed_m_s": 120.0,
                    "altitude_m": 800.0,
                },
            },
            "ugv": {"count": n - n_uav, "sysid_base": 1, "spawn": {"kind": "grid"}},
        }
    )


def _drive_rovers(r: SimRunner) -> None:
    """Arm every rover and send it home to a far point, so all of them move during the run."""
    if "ugv" not in r.kinds:
        return
    f = r.fleet("ugv")
    with r.lock:
        for i in range(f.n):
            f.arm(i, True)
            f.home_ned_m[i] = (5000.0, 5000.0, 0.0)
            f.set_mode(i, RTL)
        f.events.clear()


def run_fleet(n: int, seconds: float = 4.0, warmup_s: float = 1.0) -> FleetResult:
    """Run N vehicles for `seconds` of wall time after a warm-up; measure pacing and CPU."""
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    try:
        r = SimRunner(fleet_scenario(n), gcs=sink.getsockname(), time_scale=1.0)
        _drive_rovers(r)
        r.start()
        try:
            time.sleep(warmup_s)
            s0 = (r.stats.steps, r.stats.late_steps, r.stats.telemetry_messages)
            d0 = r.stats.telemetry_datagrams
            w0, c0 = time.monotonic(), time.process_time()
            r.stats.max_lag_s = 0.0
            time.sleep(seconds)
            w1, c1 = time.monotonic(), time.process_time()
            s1 = (r.stats.steps, r.stats.late_steps, r.stats.telemetry_messages)
            d1 = r.stats.telemetry_datagrams
            lag = r.stats.max_lag_s
        finally:
            r.stop()
        wall = w1 - w0
        return FleetResult(
            n,
            wall,
            s1[0] - s0[0],
            wall * 50.0,
            s1[1] - s0[1],
            lag,
            (c1 - c0) / wall,
            (s1[2] - s0[2]) / wall,
            (d1 - d0) / wall,
        )
    finally:
        sink.close()


def step_cost_ms(n: int, steps: int = 100) -> float:
    """CPU milliseconds per physics step (physics, events, telemetry, sends) for N vehicles."""
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    try:
        r = SimRunner(fleet_scenario(n), gcs=sink.getsockname(), time_scale=1.0)
        try:
            _drive_rovers(r)
            for _ in range(10):
                r._step()
            c0 = time.process_time()
            for _ in range(steps):
                r._step()
            return (time.process_time() - c0) / steps * 1e3
        finally:
            r.close()
    finally:
        sink.close()


def check_wire(n: int = 50, seconds: float = 1.0) -> dict[str, int]:
    """Receive a fleet's telemetry and parse every byte with our codec: type -> count."""
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    sink.settimeout(0.1)
    counts: dict[str, int] = {}
    parsers: dict[tuple, object] = {}
    with SimRunner(fleet_scenario(n), gcs=sink.getsockname(), time_scale=1.0):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                data, addr = sink.recvfrom(65535)
            except TimeoutError:
                continue
            p = parsers.setdefault(addr, new_codec(255, 190))
            for m in p.parse_buffer(data) or []:  # type: ignore[attr-defined]
                counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    sink.close()
    return counts


def packing_cost_us(rows: int = 1000, repeat: int = 20) -> tuple[float, float]:
    """Microseconds per GLOBAL_POSITION_INT: pymavlink encode+pack vs our vectorized packer."""
    mav = new_codec(1, 1)
    msg_cls = mavlink.MAVLink_global_position_int_message
    vals = [(k, 473977420 + k, 85455940, 488000, 1000, 100, -200, 5, 9000) for k in range(rows)]
    t0 = time.perf_counter()
    for _ in range(repeat):
        for v in vals:
            msg_cls(*v).pack(mav)
    t_py = (time.perf_counter() - t0) / (rows * repeat) * 1e6
    packer = VectorPacker(msg_cls)
    arr = np.array(vals)
    cols = {name: arr[:, k] for k, name in enumerate(msg_cls.fieldnames)}
    seq, sysid = np.arange(rows) & 0xFF, np.full(rows, 7)
    t0 = time.perf_counter()
    for _ in range(repeat):
        packer.pack(cols, seq, sysid, 1)
    t_vec = (time.perf_counter() - t0) / (rows * repeat) * 1e6
    return t_py, t_vec


def bench_vehicles(sizes: list[int], seconds: float) -> int:
    """Print section 1; returns the largest fleet that fits one core in real time."""
    print("== Vehicles: one sim process, 50 Hz physics, 10 Hz telemetry, time_scale 1 ==")
    t_py, t_vec = packing_cost_us()
    print(f"packing GLOBAL_POSITION_INT: pymavlink {t_py:.2f} us, ours {t_vec:.2f} us per msg")
    counts = check_wire()
    print(f"wire check (50 vehicles, 1 s): {sum(counts.values())} messages parsed, types {counts}")
    budget_ms = 0.9 * 20.0
    print(f"{'vehicles':>8} {'CPU ms/step':>11} {'% of 20 ms':>10} fits")
    best = 0
    for n in sizes:
        cost = step_cost_ms(n)
        fits = cost <= budget_ms
        print(f"{n:8d} {cost:11.2f} {cost / 20.0 * 100:10.0f} {'yes' if fits else 'no'}")
        if not fits:
            break
        best = n
    print(f"one sim process fits {best} vehicles in real time on one core (target >= 1,000)")
    if best:
        res = run_fleet(best, seconds)
        print(
            f"paced check at {best}: {res.steps / res.seconds:.1f} steps/s of 50 "
            f"({'holds' if res.holds else 'does NOT hold'}), CPU {res.cpu_fraction:.0%}, "
            f"max lag {res.max_lag_s * 1e3:.0f} ms, {res.late_steps} late steps of {res.steps}, "
            f"{res.telemetry_msg_s:,.0f} msg/s in {res.datagrams_s:,.0f} datagrams/s"
        )
    return best


def main(argv: list[str] | None = None) -> None:
    """Both sections."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="250,500,1000,1500,2000,3000")
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--skip-gcs", action="store_true", help="only the vehicle section")
    args = ap.parse_args(argv)
    bench_vehicles([int(s) for s in args.sizes.split(",")], args.seconds)
    if not args.skip_gcs:
        print()
        print("== Control center: telemetry ingest (bench/gcs_ingest.py) ==")
        from bench import gcs_ingest

        gcs_ingest.main()


if __name__ == "__main__":
    main()

"""One process hosting many simulated vehicles: vectorized physics, thin I/O, paced by the clock.

The loop runs physics steps at absolute wall deadlines `t0 + k dt / time_scale` (no drift);
when it falls behind it runs the missed steps back to back and counts them in `stats.late_steps`
(never silently slowing simulated time). Between steps it waits in one selector over every
vehicle socket. After each step: fleet events -> endpoints, due telemetry -> one datagram per
vehicle, netem releases, search observations.

Tests use `SimRunner(...).start()` (a background thread), `vehicles`, `truth()` and `stop()`.
The runner composes the layers below it (fleets, link, world) and nothing below imports it.
"""

from __future__ import annotations

import contextlib
import math
import os
import resource
import selectors
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gcs.config.network import NetworkConfig
from gcs.config.scenario import Scenario
from gcs.domain.frames import GeoOrigin
from gcs.link.codec import load_or_create_key
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.assignment import VehicleSlot, assign_vehicles
from vehicles_sim.fleet.base import FleetBase
from vehicles_sim.fleet.uav import UavFleet
from vehicles_sim.fleet.ugv import UgvFleet
from vehicles_sim.link.context import Address, KindLinkState, LinkServices
from vehicles_sim.link.endpoint import VehicleEndpoint
from vehicles_sim.link.telemetry import KindContext, KindTelemetry, build_streams, stream_defs
from vehicles_sim.netem import DOWNLINK_DIRECTION, UPLINK_DIRECTION, Netem
from vehicles_sim.params import UAV_PARAMS, UGV_PARAMS, ParamSpec
from vehicles_sim.search_obs import SearchObserver
from vehicles_sim.spawn import initial_states, seeded

MAX_CATCH_UP_STEPS = 20  # steps per loop pass before input is serviced again
UPLOAD_POLL_S = 0.05  # how often pending mission uploads are checked for timeouts


@dataclass
class RunnerStats:
    """Pacing and traffic counters (the bench and tests read them)."""

    steps: int = 0
    late_steps: int = 0
    max_lag_s: float = 0.0
    telemetry_messages: int = 0
    telemetry_datagrams: int = 0
    step_time_s: float = 0.0
    telemetry_time_s: float = 0.0
    io_time_s: float = 0.0


@dataclass
class KindRuntime:
    """Everything per vehicle kind: fleet, telemetry (with the link counters), endpoints."""

    fleet: FleetBase
    telemetry: KindTelemetry
    param_specs: tuple[ParamSpec, ...]
    endpoints: list[VehicleEndpoint] = field(default_factory=list)

    @property
    def link(self) -> KindLinkState:
        """Sequence numbers and signing timestamps of this kind's vehicles."""
        return self.telemetry.link


@dataclass(frozen=True, slots=True)
class VehicleInfo:
    """Where to reach one simulated vehicle."""

    index: int
    kind: str
    kind_index: int
    sysid: int
    link: int
    port: int
    gcs: Address
    api_port: int | None


def _raise_fd_limit(needed: int) -> None:
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < needed:
        target = hard if hard == resource.RLIM_INFINITY else min(hard, max(needed, soft))
        with contextlib.suppress(ValueError, OSError):
            resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))


def _netem(net: NetworkConfig, direction: str, seed: str) -> Netem:
    # netem.py's direction tables are dict[str, str] whose values are the members of
    # gcs.config.network.Direction; netem.py is being reworked elsewhere, so not retyped here.
    return Netem(net.impairment(direction), seed)  # type: ignore[arg-type]


def follow_radius_m(scenario: Scenario) -> float:
    """r_circle = v_min / omega_circle when the scenario flocks (6.2.3), else the loiter radius."""
    if scenario.flocking is not None:
        return scenario.uav.airframe.v_min_m_s / scenario.flocking.uav.omega_circle_rad_s
    return scenario.uav.loiter_radius_m


class SimRunner:
    """All vehicles of a scenario in this process, each on its own UDP socket and sysid."""

    def __init__(
        self,
        scenario: Scenario,
        gcs: Address | None = None,
        api_base_port: int | None = None,
        time_scale: float | None = None,
        bind_host: str = "127.0.0.1",
        seed: int | None = None,
    ) -> None:
        self.scenario = scenario
        self.gcs = gcs or (scenario.link.gcs_host, scenario.link.gcs_port)
        self.api_base_port = api_base_port
        self.time_scale = float(time_scale or scenario.time_scale)
        if not math.isfinite(self.time_scale) or self.time_scale <= 0:
            raise ValueError(f"time_scale must be > 0, got {self.time_scale}")
        self.dt_s = 1.0 / scenario.sim.physics_hz
        self.seed = scenario.seed if seed is None else seed
        home = scenario.home
        self.origin = GeoOrigin(home.lat_deg, home.lon_deg, home.alt_m)
        signing = scenario.link.signing
        self.services = LinkServices(
            self.origin,
            load_or_create_key(signing.key_file) if signing.enabled else None,
            bool(signing.allow_unsigned),
        )
        self.stats = RunnerStats()
        self.t_s = 0.0
        self.step_count = 0
        self.lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.slots = assign_vehicles(
            scenario.uav.count, scenario.uav.sysid_base, scenario.ugv.count, scenario.ugv.sysid_base
        )
        _raise_fd_limit(len(self.slots) + 256)
        self.kinds: dict[str, KindRuntime] = {}
        self._uav_fleet: UavFleet | None = None
        self._build_fleets()
        self.selector = selectors.DefaultSelector()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self.selector.register(self._wake_r, selectors.EVENT_READ, self._drain_wake)
        self.endpoints: list[VehicleEndpoint] = []
        try:
            self._open_endpoints(bind_host)
        except BaseException:
            self.close()
            raise
        self.search = None
        if scenario.world is not None and self._uav_fleet is not None:
            self.search = SearchObserver.for_scenario(
                scenario.world, self._uav_fleet, self.kinds["uav"].endpoints, self.seed
            )
        self.step_hooks: list[Callable[[float], None]] = []  # called after every physics step
        if scenario.faults:
            from vehicles_sim.faults import FaultInjector

            self.faults = FaultInjector(self, list(scenario.faults))
            self.step_hooks.append(self.faults)

    # ---- construction ----------------------------------------------------------------------------
    def _build_fleets(self) -> None:
        sc = self.scenario
        rng = np.random.default_rng(self.seed)
        fastest = max(sc.sim.telemetry_hz, sc.sim.heartbeat_hz)
        if sc.uav.count:
            st = initial_states(seeded(sc.uav.spawn, self.seed), sc.uav.count)
            timeout = 5.0
            if sc.flocking is not None:
                timeout = max(5.0, 2.0 * sc.flocking.n_tau * sc.flocking.period_s)
            uav = UavFleet(
                [sc.uav.airframe] * sc.uav.count,
                st.uav_state(),
                self.origin,
                sc.uav.loiter_radius_m,
                follow_radius_m(sc),
                timeout,
            )
            uav.failsafe_action[:] = 1 if sc.link.uav_failsafe_action == "rtl" else 0
            self._uav_fleet = uav
            self._add_kind("uav", uav, mavlink.MAV_TYPE_FIXED_WING, UAV_PARAMS, rng, fastest)
        if sc.ugv.count:
            st = initial_states(seeded(sc.ugv.spawn, self.seed), sc.ugv.count)
            n_tau = sc.flocking.n_tau if sc.flocking is not None else 3
            ugv = UgvFleet(
                st.pos_ned_m[:, :2],
                st.velocity_ne_m_s(),
                sc.ugv.accel_max_m_s2,
                sc.ugv.speed_max_m_s,
                self.origin,
                n_tau,
            )
            self._add_kind("ugv", ugv, mavlink.MAV_TYPE_GROUND_ROVER, UGV_PARAMS, rng, fastest)

    def _add_kind(
        self,
        kind: str,
        fleet: FleetBase,
        mav_type: int,
        specs: tuple[ParamSpec, ...],
        rng: np.random.Generator,
        fastest_hz: float,
    ) -> None:
        sc = self.scenario
        fleet.gcs_timeout_s[:] = sc.link.gcs_failsafe_timeout_s
        fleet.offboard_loss_s[:] = sc.sim.offboard_loss_s
        n = fleet.n
        slots = [s for s in self.slots if s.kind == kind]
        sysid = np.array([s.sysid for s in slots], dtype=np.int64)
        uid = np.frombuffer(os.urandom(8 * n), dtype=np.uint64).copy()
        ctx = KindContext(fleet, self.origin, mav_type, sysid, uid, np.zeros(n, dtype=np.int64))
        defs = stream_defs(fleet.capabilities, sc.sim.telemetry_hz, sc.sim.heartbeat_hz)
        streams = build_streams(defs, n, self.dt_s, fastest_hz, rng)
        link = KindLinkState(sysid, np.array([s.link for s in slots]), self.services.signing_key)
        self.kinds[kind] = KindRuntime(fleet, KindTelemetry(ctx, streams, link), specs)

    def _open_endpoints(self, bind_host: str) -> None:
        net = self.scenario.network
        host, port = self.gcs
        for slot in self.slots:
            rt = self.kinds[slot.kind]
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                sock.setblocking(False)
                with contextlib.suppress(OSError):  # absorb bursts (capped by rmem_max)
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
                sock.bind((bind_host, 0))
            except OSError:
                sock.close()
                raise
            api = None
            if self.api_base_port is not None:
                api = ("127.0.0.1", self.api_base_port + slot.index)
            up_dir, down_dir = UPLINK_DIRECTION[slot.kind], DOWNLINK_DIRECTION[slot.kind]
            ep = VehicleEndpoint(
                self.services,
                rt.fleet,
                rt.telemetry,
                rt.param_specs,
                slot,
                sock,
                (host, port + slot.link),
                api,
                _netem(net, up_dir, f"{self.seed}:{slot.index}:{up_dir}"),
                _netem(net, down_dir, f"{self.seed}:{slot.index}:{down_dir}"),
            )
            rt.endpoints.append(ep)
            self.endpoints.append(ep)
            self.selector.register(sock, selectors.EVENT_READ, ep.on_readable)

    # ---- public API ------------------------------------------------------------------------------
    @property
    def signing_key(self) -> bytes | None:
        """The MAVLink 2 signing key in force (None: unsigned)."""
        return self.services.signing_key

    @property
    def vehicles(self) -> list[VehicleInfo]:
        """Every vehicle's identity and ports, in global index order."""
        return [
            VehicleInfo(
                ep.slot.index,
                ep.slot.kind,
                ep.slot.kind_index,
                ep.sysid,
                ep.slot.link,
                ep.local_port,
                ep.gcs_addr,
                None if ep.api_addr is None else ep.api_addr[1],
            )
            for ep in self.endpoints
        ]

    def endpoint(self, index: int) -> VehicleEndpoint:
        """The endpoint of global vehicle `index`."""
        return self.endpoints[index]

    def fleet(self, kind: str) -> FleetBase:
        """The UAV or UGV fleet (ground truth: tests and the bench only)."""
        return self.kinds[kind].fleet

    def truth(self) -> dict[str, Any]:
        """A consistent copy of the ground truth (positions, velocities, modes, armed)."""
        with self.lock:
            out: dict[str, Any] = {"t_s": self.t_s}
            for kind, rt in self.kinds.items():
                f = rt.fleet
                out[kind] = {
                    "pos_ned_m": f.position_ned_m().copy(),
                    "vel_ned_m_s": f.velocity_ned_m_s().copy(),
                    "mode": f.mode.copy(),
                    "armed": f.armed.copy(),
                    **f.truth_extras(),
                }
            return out

    def counters(self) -> dict[str, int]:
        """Endpoint counters summed over the fleet, plus netem totals."""
        total: dict[str, int] = {}
        for ep in self.endpoints:
            for k, v in ep.counters.as_dict().items():
                total[k] = total.get(k, 0) + v
        total["netem_dropped"] = sum(
            ep.netem_up.dropped + ep.netem_down.dropped for ep in self.endpoints
        )
        return total

    def start(self) -> SimRunner:
        """Run the loop in a background thread."""
        if self._thread is not None:
            raise RuntimeError("runner already started")
        self._thread = threading.Thread(target=self.run, name="vehicles-sim", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 5.0) -> None:
        """Stop the loop, join the thread and close every socket."""
        self._stop.set()
        with contextlib.suppress(OSError):
            self._wake_w.send(b"x")
        if self._thread is not None:
            self._thread.join(timeout_s)
            self._thread = None
        self.close()

    def close(self) -> None:
        """Close sockets (idempotent)."""
        for ep in getattr(self, "endpoints", []):
            with contextlib.suppress(Exception):
                self.selector.unregister(ep.sock)
            ep.sock.close()
        for s in (getattr(self, "_wake_r", None), getattr(self, "_wake_w", None)):
            if s is not None:
                s.close()

    def __enter__(self) -> SimRunner:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ---- the loop --------------------------------------------------------------------------------
    def _drain_wake(self) -> None:
        with contextlib.suppress(OSError):
            self._wake_r.recv(64)

    def run(self) -> None:
        """The pacing loop (blocks until `stop`)."""
        wall0 = time.monotonic()
        period = self.dt_s / self.time_scale
        stats = self.stats
        next_poll = wall0
        while not self._stop.is_set():
            now = time.monotonic()
            target = int((now - wall0) / period)
            ran = 0
            with self.lock:
                while self.step_count < target and ran < MAX_CATCH_UP_STEPS:
                    lag = now - (wall0 + (self.step_count + 1) * period)
                    if lag > period:
                        stats.late_steps += 1
                        stats.max_lag_s = max(stats.max_lag_s, lag)
                    self._step()
                    ran += 1
            t_io = time.monotonic()
            behind = self.step_count < int((t_io - wall0) / period)
            timeout = 0.0 if behind else max(0.0, wall0 + (self.step_count + 1) * period - t_io)
            for key, _ in self.selector.select(timeout):
                with self.lock:
                    key.data()
            polls = self.services.polls
            if polls and t_io >= next_poll:
                next_poll = t_io + UPLOAD_POLL_S
                with self.lock:
                    polls.poll(t_io)
            stats.io_time_s += time.monotonic() - t_io

    def _step(self) -> None:
        t0 = time.perf_counter()
        t = (self.step_count + 1) * self.dt_s
        for rt in self.kinds.values():
            rt.fleet.step(t, self.dt_s)
        self.step_count += 1
        self.t_s = t
        self.stats.steps += 1
        for rt in self.kinds.values():
            events, rt.fleet.events = rt.fleet.events, []
            for ev in events:
                rt.endpoints[ev.index].handle_event(ev)
        t1 = time.perf_counter()
        self.stats.step_time_s += t1 - t0
        if self.search is not None:
            self.search.step(t)
        for hook in self.step_hooks:
            hook(t)
        for rt in self.kinds.values():
            self._telemetry(rt, t)
        self.services.delay.release(t)
        self.stats.telemetry_time_s += time.perf_counter() - t1

    def _telemetry(self, rt: KindRuntime, t: float) -> None:
        buckets, count = rt.telemetry.due_frames(t)
        eps = rt.endpoints
        for i, frames in buckets.items():
            eps[i].broadcast(frames[0] if len(frames) == 1 else b"".join(frames))
        self.stats.telemetry_messages += count
        self.stats.telemetry_datagrams += len(buckets)


def slot_summary(slots: list[VehicleSlot]) -> str:
    """'6 uav + 10 ugv on 1 link(s)'."""
    n_uav = sum(s.kind == "uav" for s in slots)
    links = len({s.link for s in slots}) if slots else 0
    return f"{n_uav} uav + {len(slots) - n_uav} ugv on {links} link(s)"

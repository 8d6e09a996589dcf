"""A live control center for API and browser tests: GcsRuntime + faces in a background loop.

The GCS runs exactly as `swarmgcs gcs` composes it (GcsRuntime + start_faces) on free loopback
ports, in its own thread and asyncio loop, so synchronous clients (httpx, websockets, the
playwright browser) talk to it over real sockets. `restart()` stops the whole runtime and
starts a fresh one on the same UDP and HTTP ports (what a GCS restart looks like to a fleet
and a dashboard).
"""

from __future__ import annotations

import asyncio
import math
import threading
from collections.abc import Awaitable, Callable, Sequence
from typing import Any

from gcs.api.serve import Faces, start_faces
from gcs.config import Scenario, load_scenario
from gcs.link.dialect import swarmgcs as mav
from gcs.services.missions import ProgramFactory
from gcs.services.runtime import GcsRuntime, RuntimeOptions, TruthSource
from tests.mavpeer import RawPeer

TOKEN = "test-token-0123456789abcdef"
AUTH = {"Authorization": f"Bearer {TOKEN}"}


class LiveGcs:
    """Context manager: a running GcsRuntime with API (and optionally the 3D view)."""

    def __init__(
        self,
        scenario: Scenario | str = "heterogeneous",
        overrides: Sequence[str] = ("time_scale=10",),
        viser: bool = False,
        token: str = TOKEN,
        truth: TruthSource | None = None,
        program_factory: ProgramFactory | None = None,
        udp_port: int = 0,
        http_port: int = 0,
    ) -> None:
        # the API tests drive the control center with raw peers that do not sign
        unsigned = [*overrides, "link.signing.enabled=false"]
        self.scenario = (
            scenario if isinstance(scenario, Scenario) else load_scenario(scenario, unsigned)
        )
        self.viser = viser
        self.token = token
        self.truth = truth
        self.program_factory = program_factory
        self.udp_port = udp_port
        self.http_port = http_port
        self.viser_port = 0
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True, name="live-gcs")
        self.runtime: GcsRuntime | None = None
        self.faces: Faces | None = None

    # -- lifecycle -------------------------------------------------------------------------------
    def __enter__(self) -> LiveGcs:
        self.thread.start()
        self.call(self._start)
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.call(self._stop, timeout=20.0)
        finally:
            self.loop.call_soon_threadsafe(self.loop.stop)
            self.thread.join(10.0)
            self.loop.close()

    async def _start(self) -> None:
        options = RuntimeOptions(
            listen=("127.0.0.1", self.udp_port),
            http=("127.0.0.1", self.http_port),
            viser_port=self.viser_port if self.viser else None,
            api_token=self.token,
        )
        rt = GcsRuntime(self.scenario, options)
        rt.truth = self.truth
        if self.program_factory is not None:
            rt.missions.program_factory = self.program_factory
        await rt.start()
        self.runtime = rt
        self.faces = await start_faces(rt)
        self.udp_port = rt.cc.addresses[0][1]
        assert self.faces.api is not None
        self.http_port = self.faces.api.port
        if self.faces.scene is not None:
            self.viser_port = self.faces.scene.port or 0

    async def _stop(self) -> None:
        if self.runtime is not None:
            await self.runtime.stop()
            self.runtime = None

    def restart(self) -> None:
        """Stop everything and start a new runtime on the same ports."""
        self.call(self._stop, timeout=20.0)
        self.call(self._start)

    def call(self, fn: Callable[[], Awaitable[Any]], timeout: float = 15.0) -> Any:
        """Run a coroutine function in the GCS loop and wait for its result."""
        return asyncio.run_coroutine_threadsafe(fn(), self.loop).result(timeout)

    # -- addresses -------------------------------------------------------------------------------
    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.http_port}"

    @property
    def ws_url(self) -> str:
        return f"ws://127.0.0.1:{self.http_port}/api/v1/stream"

    @property
    def viser_url(self) -> str:
        return f"http://127.0.0.1:{self.viser_port}/"

    @property
    def udp(self) -> tuple[str, int]:
        return ("127.0.0.1", self.udp_port)


class MovingPeer(RawPeer):
    """A RawPeer that flies a circle: heartbeat, position, attitude and battery on a timer."""

    def __init__(
        self,
        sysid: int,
        mav_type: int,
        centre_ne_m: tuple[float, float],
        radius_m: float,
        speed_m_s: float,
        alt_m: float = 0.0,
        ack_policy: Callable[[object], int | None] | None = None,
    ) -> None:
        super().__init__(sysid, mav_type, ack_policy)
        self.centre = centre_ne_m
        self.radius = radius_m
        self.speed = speed_m_s
        self.alt = alt_m
        self.t_s = 0.0
        self.battery_pct = 87
        self._task: asyncio.Task | None = None

    def state_at(self, t_s: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Position and velocity (NED) on the circle at time t_s."""
        w = self.speed / self.radius
        a = w * t_s + self.sysid
        n = self.centre[0] + self.radius * math.cos(a)
        e = self.centre[1] + self.radius * math.sin(a)
        vn, ve = -self.speed * math.sin(a), self.speed * math.cos(a)
        return (n, e, -self.alt), (vn, ve, 0.0)

    async def run(self, rate_hz: float = 10.0, heartbeat_every: int = 1) -> None:
        """Stream telemetry (rate_hz, wall) until cancelled."""
        k = 0
        while True:
            if k % heartbeat_every == 0:
                self.heartbeat(custom_mode=0, armed=False)
                self.send(
                    mav.MAVLink_sys_status_message(
                        0, 0, 0, 0, 15800, -1, self.battery_pct, 0, 0, 0, 0, 0, 0
                    )
                )
            pos, vel = self.state_at(self.t_s)
            self.position(pos, vel)
            yaw = math.atan2(vel[1], vel[0])
            self.send(mav.MAVLink_attitude_message(self.time_boot_ms, 0.0, 0.0, yaw, 0, 0, 0))
            self.t_s += 1.0 / rate_hz
            k += 1
            await asyncio.sleep(1.0 / rate_hz)


class PeerFleet:
    """n_ugv rovers on a small circle and n_uav fixed-wings on a big one, in the GCS loop."""

    def __init__(
        self,
        live: LiveGcs,
        n_ugv: int = 2,
        n_uav: int = 1,
        rate_hz: float = 10.0,
        ack_policy: Callable[[object], int | None] | None = None,
    ) -> None:
        self.live = live
        self.rate_hz = rate_hz
        self.peers = [
            MovingPeer(
                101 + i, mav.MAV_TYPE_GROUND_ROVER, (1000, 1000), 30 + 5 * i, 5, 0, ack_policy
            )
            for i in range(n_ugv)
        ] + [
            MovingPeer(
                1 + i, mav.MAV_TYPE_FIXED_WING, (1000, 1000), 800, 100, 300 + 50 * i, ack_policy
            )
            for i in range(n_uav)
        ]

    async def _start(self) -> None:
        for p in self.peers:
            await p.open(self.live.udp)
            p._task = asyncio.get_running_loop().create_task(p.run(self.rate_hz))

    async def _stop(self) -> None:
        for p in self.peers:
            if p._task is not None:
                p._task.cancel()
            p.close()

    def __enter__(self) -> PeerFleet:
        self.live.call(self._start)
        return self

    def __exit__(self, *exc: object) -> None:
        self.live.call(self._stop)

    @property
    def ids(self) -> list[str]:
        return [f"0-{p.sysid}" for p in self.peers]


def wait_until(pred: Callable[[], bool], timeout_s: float, what: str, poll_s: float = 0.05) -> None:
    """Poll pred() until true or fail naming what was awaited."""
    import time

    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(poll_s)

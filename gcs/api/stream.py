"""WebSocket stream of fleet state and mission metrics: newest state per key, never a backlog.

One hub task samples the control center at `stream_hz` (wall clock) and publishes payloads by
key ("vehicle:0-101", "mission:m1", "metrics:m1", "overlay:m1", "events"). Every client owns a
LatestBuffer: a publish overwrites the key's pending value, so a client whose socket is slow
receives the newest state of every key in its next message instead of a queue of stale ones.
Memory per client is bounded by the number of keys, whatever the client's speed.

Wire format (JSON text frames, server -> client):
  {"type": "hello", "api": "v1", "stream_hz": ..., "truth_available": bool, "viser_port": ...}
  {"type": "update", "seq": n, "t_s": sim time, "sent_unix_ms": wall ms, "coalesced": k,
   "items": {key: payload | null}}
`vehicle:*` payloads are VehicleOut, `mission:*` MissionOut, `metrics:*`
{"summary": {...}, "latest": {series: [t_s, value]}}, `overlay:*` the program's overlay,
`events` the newest fleet events [{t_s, kind, vehicle, detail}].

Client -> server (optional): {"type": "flow", "window": k} then {"type": "ack", "seq": n} per
update: credit-based flow control (see _Flow), which the dashboard uses so that a slow browser
is never more than k updates behind. Anything else is ignored; the socket's maximum message
size bounds what a client can send.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from starlette.websockets import WebSocket, WebSocketDisconnect

from gcs.api.serialize import latest_points, mission_dict, program_layers, vehicle_dict
from gcs.domain.jsonable import jsonable
from gcs.domain.mission import MissionState
from gcs.services.background import BackgroundLoop
from gcs.services.missions import Mission
from gcs.services.runtime import GcsRuntime

log = logging.getLogger(__name__)

EVENTS_KEPT = 30



def _layer_names(mission: Mission) -> list[str]:
    return list(program_layers(mission))


class LatestBuffer:
    """Pending payloads by key; put() overwrites, take() waits for and drains everything.

    Values are opaque here (the hub stores pre-encoded JSON text)."""

    def __init__(self) -> None:
        self._items: dict[str, Any] = {}
        self._ready = asyncio.Event()
        self.coalesced = 0

    def put(self, key: str, value: Any) -> None:
        """Replace the key's pending value (counting the overwritten one as coalesced)."""
        if key in self._items:
            self.coalesced += 1
        self._items[key] = value
        self._ready.set()

    def __len__(self) -> int:
        return len(self._items)

    def take_nowait(self) -> dict[str, Any]:
        """Everything pending (possibly empty), clearing the buffer."""
        items, self._items = self._items, {}
        self._ready.clear()
        return items

    async def take(self) -> dict[str, Any]:
        """Wait until something is pending, then drain it."""
        while not self._items:
            self._ready.clear()
            await self._ready.wait()
        return self.take_nowait()


class StreamHub:
    """Samples the runtime and fans payloads out to every subscribed client's LatestBuffer."""

    def __init__(
        self,
        runtime: GcsRuntime,
        stream_hz: float = 10.0,
        metrics_hz: float = 1.0,
        overlay_hz: float = 2.0,
        digits: int = 2,
        viser_port: Callable[[], int | None] = lambda: None,
    ) -> None:
        self.runtime = runtime
        self.stream_hz = stream_hz
        self.metrics_period_s = 1.0 / metrics_hz
        self.overlay_period_s = 1.0 / overlay_hz
        self.digits = digits
        self.viser_port = viser_port
        self.clients: set[LatestBuffer] = set()
        self.last: dict[str, str] = {}  # key -> JSON text of the newest payload
        self.published = 0
        self._loop = BackgroundLoop("api-stream", self._run)
        self._next_metrics = 0.0
        self._next_overlay = 0.0
        self._events_mark: tuple[int, int] = (0, 0)
        self._failures: set[str] = set()
        self._layer_names: dict[str, list[str]] = {}
        self._mission_sig: dict[str, tuple] = {}

    # -- subscriptions -------------------------------------------------------------------------
    def subscribe(self) -> LatestBuffer:
        """A new client's buffer, primed with the newest payload of every key."""
        if not self.clients:  # the hub idles without clients: sample now, not stale state
            self._guarded("poll", lambda: self.poll(time.monotonic()))
        buf = LatestBuffer()
        for key, value in self.last.items():
            buf.put(key, value)
        self.clients.add(buf)
        self.ensure_started()
        return buf

    def unsubscribe(self, buf: LatestBuffer) -> None:
        """Forget a client."""
        self.clients.discard(buf)

    def publish(self, key: str, value: Any) -> None:
        """Send a payload to every client unless it equals the last one sent for the key.

        The payload is JSON-encoded once here (not once per client): buffers hold text, and
        each client's message is assembled from the texts of its pending keys.
        """
        text = json.dumps(value, allow_nan=False, separators=(",", ":"))
        if self.last.get(key) == text:
            return
        self.last[key] = text
        self.published += 1
        for buf in self.clients:
            buf.put(key, text)

    # -- sampling ------------------------------------------------------------------------------
    def ensure_started(self) -> None:
        """Start the sampling task in the running loop (idempotent)."""
        self._loop.start()

    async def stop(self) -> None:
        """Stop sampling."""
        await self._loop.stop()

    async def _run(self) -> None:
        period = 1.0 / self.stream_hz
        while True:
            t0 = time.monotonic()
            try:
                if self.clients:  # nobody listening: no work
                    self.poll(t0)
            except Exception:  # a sampling bug must not end the stream for everyone
                log.exception("stream sampling failed")
            await asyncio.sleep(max(0.0, period - (time.monotonic() - t0)))

    def _guarded(self, what: str, fn: Callable[[], Any]) -> Any:
        try:
            value = fn()
        except Exception:
            if what not in self._failures:
                self._failures.add(what)
                log.exception("stream: %s failed (further failures not logged)", what)
            return None
        self._failures.discard(what)
        return value

    def poll(self, wall_s: float) -> None:
        """Publish what changed: vehicles every tick, metrics and overlay at their own rates."""
        rt = self.runtime
        now = rt.cc.clock.now_s()
        for vid, rec in rt.cc.store.records.items():  # records, not a frozen snapshot per tick
            self.publish(f"vehicle:{vid}", vehicle_dict(rec, now, self.digits))
        active = rt.missions.active()
        refresh = wall_s >= self._next_overlay
        for m in rt.missions.list():
            if m.id not in self._layer_names or (refresh and m is active):
                names = self._guarded(f"layers {m.id}", partial(_layer_names, m))
                self._layer_names[m.id] = names or []
            mr = m.record
            sig = (mr.state, len(mr.history), mr.reason, tuple(self._layer_names[m.id]))
            if self._mission_sig.get(m.id) != sig:  # rebuild a mission's payload only on change
                self._mission_sig[m.id] = sig
                self.publish(f"mission:{m.id}", mission_dict(m, self._layer_names[m.id]))
        self._publish_events()
        self._publish_safety()
        if active is None or active.program is None:
            return
        program = active.program
        if wall_s >= self._next_metrics:
            self._next_metrics = wall_s + self.metrics_period_s
            metrics = self._guarded(f"metrics {active.id}", program.metrics)
            if isinstance(metrics, dict):
                self.publish(
                    f"metrics:{active.id}",
                    {
                        "summary": jsonable(metrics.get("summary", {})),
                        "latest": latest_points(metrics.get("series", {})),
                    },
                )
        if wall_s >= self._next_overlay:
            self._next_overlay = wall_s + self.overlay_period_s
            overlay = self._guarded(f"overlay {active.id}", program.overlay)
            if isinstance(overlay, dict):
                self.publish(f"overlay:{active.id}", jsonable(overlay))

    def _publish_safety(self) -> None:
        """The pairs inside a safety threshold (publish() sends only changes: usually none)."""
        self.publish("safety", {"alerts": self.runtime.cc.safety.alerts()})

    def _publish_events(self) -> None:
        events = self.runtime.cc.store.events
        mark = (len(events), id(events[-1]) if events else 0)
        if mark == self._events_mark:
            return
        self._events_mark = mark
        recent = list(events)[-EVENTS_KEPT:]
        self.publish(
            "events",
            [
                {
                    "t_s": round(e.t_s, 2),
                    "kind": e.kind,
                    "vehicle": None if e.vehicle is None else str(e.vehicle),
                    "detail": e.detail,
                }
                for e in recent
            ],
        )

    def hello(self) -> dict[str, Any]:
        """The first message a client gets."""
        return {
            "type": "hello",
            "api": "v1",
            "stream_hz": self.stream_hz,
            "truth_available": self.runtime.truth is not None,
            "viser_port": self.viser_port(),
            "states": [s.value for s in MissionState],
        }


def origin_allowed(websocket: WebSocket, allowed_origins: frozenset[str]) -> bool:
    """Same-origin (Origin's host:port equals Host) or an explicitly allowed origin.

    Browsers send Origin on every WebSocket handshake and do not apply CORS to WebSockets, so
    without this check any web page could read the fleet's state from a loopback GCS.
    Non-browser clients (no Origin header) are allowed.
    """
    origin = websocket.headers.get("origin")
    if origin is None:
        return True
    if origin in allowed_origins or "*" in allowed_origins:
        return True
    host = websocket.headers.get("host", "")
    _, _, origin_host = origin.partition("://")
    return bool(host) and origin_host == host


def update_text(seq: int, t_s: float, coalesced: int, items: dict[str, str]) -> str:
    """One update message from pre-encoded payload texts (keys are plain ASCII names)."""
    head = json.dumps(
        {
            "type": "update",
            "seq": seq,
            "t_s": round(t_s, 3),
            "sent_unix_ms": round(time.time() * 1000.0, 1),
            "coalesced": coalesced,
        },
        separators=(",", ":"),
    )
    body = ",".join(f"{json.dumps(key)}:{text}" for key, text in items.items())
    return f'{head[:-1]},"items":{{{body}}}}}'


class _Flow:
    """Optional credit-based flow control: at most `window` updates not yet acknowledged.

    A client that sends {"type": "flow", "window": k} must then ack each update with
    {"type": "ack", "seq": n}; the server sends nothing while k updates are unacknowledged,
    so its LatestBuffer coalesces instead of the kernel's socket buffers filling with stale
    states. Clients that never ask get plain TCP backpressure.
    """

    def __init__(self) -> None:
        self.window: int | None = None
        self.sent = 0
        self.acked = 0
        self.credit = asyncio.Event()
        self.credit.set()

    def on_text(self, text: str) -> None:
        try:
            msg = json.loads(text)
        except ValueError:
            return
        if not isinstance(msg, dict):
            return
        kind, value = msg.get("type"), msg.get("window", msg.get("seq"))
        if not isinstance(value, int) or isinstance(value, bool):
            return
        if kind == "flow" and 1 <= value <= 1000:
            self.window = value
            self.acked = self.sent
        elif kind == "ack":
            self.acked = max(self.acked, min(value, self.sent))
        self._update()

    def on_sent(self) -> None:
        self.sent += 1
        self._update()

    def _update(self) -> None:
        if self.window is None or self.sent - self.acked < self.window:
            self.credit.set()
        else:
            self.credit.clear()


async def _first(*aws: object) -> set[asyncio.Future]:
    futs = [asyncio.ensure_future(a) for a in aws]  # type: ignore[call-overload]
    done, pending = await asyncio.wait(futs, return_when=asyncio.FIRST_COMPLETED)
    for f in pending:
        f.cancel()
    return done


async def serve_stream(
    websocket: WebSocket, hub: StreamHub, allowed_origins: frozenset[str]
) -> None:
    """One client: hello, then updates from its LatestBuffer until it disconnects."""
    if not origin_allowed(websocket, allowed_origins):
        await websocket.close(code=1008, reason="origin not allowed")
        return
    await websocket.accept()
    buf = hub.subscribe()
    gone = asyncio.Event()
    flow = _Flow()

    async def read_incoming() -> None:
        try:
            while True:
                msg = await websocket.receive()
                if msg["type"] == "websocket.disconnect":
                    break
                if msg.get("text"):
                    flow.on_text(msg["text"])
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            gone.set()

    reader = asyncio.get_running_loop().create_task(read_incoming())
    try:
        await websocket.send_text(json.dumps(hub.hello()))
        while not gone.is_set():
            if not flow.credit.is_set():
                await _first(flow.credit.wait(), gone.wait())
                continue
            take = asyncio.ensure_future(buf.take())
            done = await _first(take, gone.wait())
            if take not in done:
                break
            await websocket.send_text(
                update_text(
                    flow.sent + 1, hub.runtime.cc.clock.now_s(), buf.coalesced, take.result()
                )
            )
            flow.on_sent()
    except (WebSocketDisconnect, RuntimeError, ConnectionError):
        pass
    except Exception:
        log.exception("stream client failed")
    finally:
        hub.unsubscribe(buf)
        reader.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await reader

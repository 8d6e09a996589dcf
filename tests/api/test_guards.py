"""Guards: request size, Host header, CORS closed by default, loopback binds, process survives."""

from __future__ import annotations

import asyncio
import contextlib
import socket
from pathlib import Path

import httpx
import pytest

from gcs.api import ApiSettings, create_app
from gcs.api.serve import start_faces
from gcs.config import load_scenario
from gcs.services.runtime import GcsRuntime, RuntimeOptions
from tests.api.live import AUTH, TOKEN, LiveGcs


def test_oversized_bodies_get_413(live: LiveGcs, client: httpx.Client) -> None:
    big = b'{"scenario": "' + b"x" * (2 << 20) + b'"}'
    r = client.post(
        "/api/v1/missions", content=big, headers={**AUTH, "Content-Type": "application/json"}
    )
    assert r.status_code == 413

    def chunks():  # no Content-Length: counted while streaming
        yield b'{"scenario": "'
        for _ in range(40):
            yield b"y" * 65536
        yield b'"}'

    r = client.post(
        "/api/v1/missions", content=chunks(), headers={**AUTH, "Content-Type": "application/json"}
    )
    assert r.status_code == 413
    assert client.get("/api/v1/health").status_code == 200


def test_malformed_requests_never_kill_the_process(live: LiveGcs, client: httpx.Client) -> None:
    port = live.http_port
    garbage = [
        b"\x00\x01\x02 nonsense\r\n\r\n",
        b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n" + b"X-Long: " + b"a" * 70000 + b"\r\n\r\n",
        b"POST /api/v1/missions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -5\r\n\r\n",
        b"POST /api/v1/missions HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 10\r\n\r\nabc",
        b"GET /api/v1/stream HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
        b"Connection: Upgrade\r\nSec-WebSocket-Version: 99\r\n\r\n",
    ]
    for payload in garbage:
        with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
            s.sendall(payload)
            s.shutdown(socket.SHUT_WR)
            with contextlib.suppress(TimeoutError, ConnectionResetError):
                s.recv(4096)
    for body in (b"", b"null", b"[]", b'{"scenario": null}', b"\xff\xfe", b'{"a":' * 5000):
        r = client.post(
            "/api/v1/missions", content=body, headers={**AUTH, "Content-Type": "application/json"}
        )
        assert r.status_code in (400, 422), (body[:20], r.status_code)
    assert client.get("/api/v1/health").json()["status"] == "ok"


def test_foreign_host_header_is_refused(live: LiveGcs, client: httpx.Client) -> None:
    """DNS rebinding: a page served from evil.example resolving to 127.0.0.1."""
    r = client.get("/api/v1/health", headers={"Host": "evil.example"})
    assert r.status_code == 400
    assert (
        client.get("/api/v1/health", headers={"Host": f"localhost:{live.http_port}"}).status_code
        == 200
    )


def test_cors_closed_by_default(client: httpx.Client) -> None:
    origin = {"Origin": "http://elsewhere.example"}
    r = client.get("/api/v1/health", headers=origin)
    assert r.status_code == 200 and "access-control-allow-origin" not in r.headers
    r = client.options(
        "/api/v1/missions",
        headers={**origin, "Access-Control-Request-Method": "POST",
                 "Access-Control-Request-Headers": "authorization,content-type"},
    )  # fmt: skip
    assert "access-control-allow-origin" not in r.headers


def test_cors_when_configured() -> None:
    async def go() -> None:
        sc = load_scenario("heterogeneous")
        rt = GcsRuntime(sc, RuntimeOptions(listen=("127.0.0.1", 0)))
        app = create_app(rt, ApiSettings(token=TOKEN, cors_origins=("http://ops.example",)))
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1") as c:
            r = await c.options(
                "/api/v1/missions",
                headers={"Origin": "http://ops.example", "Access-Control-Request-Method": "POST"},
            )
            assert r.headers["access-control-allow-origin"] == "http://ops.example"
            r = await c.get("/api/v1/missions", headers={"Origin": "http://other.example"})
            assert "access-control-allow-origin" not in r.headers

    asyncio.run(go())


def _listening_tcp_ports() -> dict[int, str]:
    """Local port -> address of every listening TCP socket (IPv4) on this machine."""
    out: dict[int, str] = {}
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        f = line.split()
        if f[3] != "0A":  # LISTEN
            continue
        ip_hex, port_hex = f[1].split(":")
        ip = ".".join(str(int(ip_hex[i : i + 2], 16)) for i in (6, 4, 2, 0))
        out[int(port_hex, 16)] = ip
    return out


def test_everything_binds_loopback_by_default() -> None:
    async def go() -> None:
        sc = load_scenario("heterogeneous", ["time_scale=10"])
        opts = RuntimeOptions(listen=("127.0.0.1", 0), http=("127.0.0.1", 0), viser_port=0,
                              api_token=TOKEN)  # fmt: skip
        async with GcsRuntime(sc, opts) as rt:
            faces = await start_faces(rt)
            assert faces.api is not None and faces.scene is not None
            listening = _listening_tcp_ports()
            assert listening[faces.api.port] == "127.0.0.1"
            assert listening[faces.scene.port] == "127.0.0.1"  # type: ignore[index]
            assert all(addr[0] == "127.0.0.1" for addr in rt.cc.addresses)

    asyncio.run(go())
    # and the defaults of the CLI and the settings are loopback
    from gcs.apps.gcs import DEFAULT_HTTP

    assert DEFAULT_HTTP[0] == "127.0.0.1"
    assert ApiSettings(token=TOKEN).host == "127.0.0.1"
    assert load_scenario("heterogeneous").link.gcs_host == "127.0.0.1"


def test_inject_token_refused_off_loopback() -> None:
    async def go() -> None:
        sc = load_scenario("heterogeneous")
        # an operator's all-interfaces address, refused before anything binds it (no viser
        # port, and start_faces checks before creating the server): no socket leaves loopback
        opts = RuntimeOptions(
            listen=("127.0.0.1", 0), http=("0.0.0.0", 0), api_token=TOKEN, viser_port=None
        )
        async with GcsRuntime(sc, opts) as rt:
            with pytest.raises(ValueError, match="not loopback"):
                await start_faces(rt, inject_token=True)

    asyncio.run(go())


def test_token_injected_only_when_asked(live: LiveGcs, client: httpx.Client) -> None:
    page = client.get("/").text
    assert TOKEN not in page and "swarmgcs-token" not in page
    assert "static/app.js" in page

    async def go() -> None:
        sc = load_scenario("heterogeneous")
        rt = GcsRuntime(sc, RuntimeOptions(listen=("127.0.0.1", 0)))
        app = create_app(rt, ApiSettings(token=TOKEN, inject_token=True))
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1") as c:
            r = await c.get("/")
            assert f'<meta name="swarmgcs-token" content="{TOKEN}">' in r.text
            assert r.headers["cache-control"] == "no-store"

    asyncio.run(go())

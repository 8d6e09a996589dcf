"""How the real app serves the dashboard's ES modules: every module under web/ with a JavaScript
MIME type (browsers refuse module scripts otherwise), revalidated on each load, every import
resolving to a served file, nothing loaded from another origin, and the token still injected.

No browser: httpx's ASGI transport calls the app directly, in a worker thread with its own
event loop (Playwright's sync API keeps a loop running in the main thread for this package).
"""

from __future__ import annotations

import asyncio
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest
from fastapi import FastAPI

from gcs.api.app import create_app
from gcs.api.context import WEB_DIR, ApiSettings
from gcs.config import load_scenario
from gcs.services.runtime import GcsRuntime, RuntimeOptions

TOKEN = "serving-test-token-0123456789"
MODULES = sorted(p.relative_to(WEB_DIR).as_posix() for p in WEB_DIR.rglob("*.js"))
# static `import ... from "x"`, bare `import "x"` and dynamic `import("x")`
IMPORT_RE = re.compile(r"""(?:\bfrom\s*|\bimport\s*\(?\s*)["']([^"']+)["']""")


def _app(inject: bool) -> FastAPI:
    rt = GcsRuntime(load_scenario("heterogeneous"), RuntimeOptions(listen=("127.0.0.1", 0)))
    return create_app(rt, ApiSettings(token=TOKEN, inject_token=inject))


def get(app: FastAPI, path: str, headers: dict[str, str] | None = None) -> httpx.Response:
    async def go() -> httpx.Response:
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1") as c:
            return await c.get(path, headers=headers or {})

    with ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, go()).result()


@pytest.fixture(scope="module")
def app() -> FastAPI:
    return _app(inject=False)


def test_page_loads_the_entry_module(app: FastAPI) -> None:
    r = get(app, "/")
    assert r.status_code == 200
    assert '<script type="module" src="static/app.js"></script>' in r.text
    assert "script-src" not in r.headers["content-security-policy"]  # default-src 'self' only
    assert TOKEN not in r.text


@pytest.mark.parametrize("module", MODULES)
def test_module_served_as_javascript(app: FastAPI, module: str) -> None:
    r = get(app, f"/static/{module}")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/javascript"), r.headers["content-type"]
    assert r.headers["cache-control"] == "no-cache"
    assert r.headers["x-content-type-options"] == "nosniff"
    again = get(app, f"/static/{module}", {"If-None-Match": r.headers["etag"]})
    assert again.status_code == 304 and again.headers["cache-control"] == "no-cache"


def test_every_import_resolves_inside_web() -> None:
    assert "app.js" in MODULES and "js/main.js" in MODULES
    for module in MODULES:
        source = (WEB_DIR / module).read_text(encoding="utf-8")
        for spec in IMPORT_RE.findall(source):
            assert spec.startswith(("./", "../")), f"{module}: non-relative import {spec!r}"
            target = ((WEB_DIR / module).parent / spec).resolve()
            assert target.is_file(), f"{module}: {spec!r} does not exist"
            assert target.is_relative_to(WEB_DIR), f"{module}: {spec!r} leaves web/"


def test_no_external_resources() -> None:
    files = [WEB_DIR / "index.html", WEB_DIR / "style.css", *(WEB_DIR / m for m in MODULES)]
    for path in files:
        text = Path(path).read_text(encoding="utf-8")
        assert not re.search(r"""(?:src|href)\s*=\s*["'](?:https?:)?//""", text), path
        assert not re.search(r"""(?:from|import\()\s*["'](?:https?:)?//""", text), path
        assert "@import" not in text and "url(http" not in text, path


def test_token_still_injected_into_the_module_page() -> None:
    page = get(_app(inject=True), "/").text
    assert f'<meta name="swarmgcs-token" content="{TOKEN}">' in page
    assert '<script type="module" src="static/app.js"></script>' in page

"""The dashboard: GET / (index.html, optionally with the token injected) and /static/*.

The dashboard is native ES modules (web/app.js imports web/js/...), which browsers load only
with a JavaScript MIME type, so /static names it explicitly instead of trusting the platform's
MIME table; and every static answer is revalidated (no-cache: a 304 when unchanged), because a
browser mixing heuristically cached old modules with new ones fails on a changed import.
"""

from __future__ import annotations

import html
import os
from pathlib import Path

from fastapi import APIRouter, FastAPI, HTTPException, Request, WebSocket
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from starlette.responses import Response
from starlette.types import Scope

from gcs.api.context import ApiContext, Ctx
from gcs.api.stream import serve_stream

TOKEN_PLACEHOLDER = "<!--swarmgcs:token-->"
# the page may load only its own modules, styles and API (no inline script, no CDN)
PAGE_CSP = (
    "default-src 'self'; connect-src 'self' ws: wss:; "
    "img-src 'self' data: blob:; style-src 'self'; frame-ancestors 'none'"
)
PAGE_HEADERS = {
    "Cache-Control": "no-store",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Content-Security-Policy": PAGE_CSP,
}
JS_MEDIA_TYPE = "text/javascript; charset=utf-8"

router = APIRouter(include_in_schema=False)


def render_index(web_dir: Path, token: str | None) -> str:
    """index.html with the token meta tag filled in (only when injection is allowed)."""
    page = (web_dir / "index.html").read_text(encoding="utf-8")
    meta = ""
    if token is not None:
        meta = f'<meta name="swarmgcs-token" content="{html.escape(token, quote=True)}">'
    return page.replace(TOKEN_PLACEHOLDER, meta)


@router.get("/", response_class=HTMLResponse)
async def index(request: Request, ctx: Ctx) -> HTMLResponse:
    """The dashboard page (no-store: a restarted GCS may have a new token)."""
    settings = ctx.settings
    if not (settings.web_dir / "index.html").is_file():
        raise HTTPException(404, detail=f"dashboard not found in {settings.web_dir}")
    token = settings.token if settings.token_injectable() else None
    return HTMLResponse(render_index(settings.web_dir, token), headers=PAGE_HEADERS)


@router.websocket("/api/v1/stream")
async def stream(websocket: WebSocket) -> None:
    """Fleet state and mission metrics, newest per key (see gcs.api.stream)."""
    ctx: ApiContext = websocket.app.state.ctx
    await serve_stream(websocket, ctx.hub, frozenset(ctx.settings.cors_origins))


class DashboardStatic(StaticFiles):
    """StaticFiles with JavaScript MIME for modules, revalidation and nosniff (see above)."""

    def file_response(
        self,
        full_path: str | os.PathLike[str],
        stat_result: os.stat_result,
        scope: Scope,
        status_code: int = 200,
    ) -> Response:
        response = super().file_response(full_path, stat_result, scope, status_code)
        if response.status_code == 200 and str(full_path).endswith((".js", ".mjs")):
            response.headers["Content-Type"] = JS_MEDIA_TYPE
        response.headers["Cache-Control"] = "no-cache"
        response.headers["X-Content-Type-Options"] = "nosniff"
        return response


def mount_static(app: FastAPI, web_dir: Path) -> None:
    """Serve web/ (app.js, js/**, style.css) under /static."""
    if web_dir.is_dir():
        app.mount("/static", DashboardStatic(directory=web_dir), name="static")

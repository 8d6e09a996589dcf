"""The dashboard: GET / (index.html, optionally with the token injected) and /static/*."""

from __future__ import annotations

import html
from pathlib import Path

from fastapi import APIRouter, FastAPI, HTTPException, Request, WebSocket
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

from gcs.api.context import ApiContext, Ctx
from gcs.api.stream import serve_stream

TOKEN_PLACEHOLDER = "<!--swarmgcs:token-->"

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
    return HTMLResponse(
        render_index(settings.web_dir, token),
        headers={
            "Cache-Control": "no-store",
            "X-Content-Type-Options": "nosniff",
            "Referrer-Policy": "no-referrer",
            "Content-Security-Policy": "default-src 'self'; connect-src 'self' ws: wss:; "
            "img-src 'self' data: blob:; style-src 'self'; frame-ancestors 'none'",
        },
    )


@router.websocket("/api/v1/stream")
async def stream(websocket: WebSocket) -> None:
    """Fleet state and mission metrics, newest per key (see gcs.api.stream)."""
    ctx: ApiContext = websocket.app.state.ctx
    await serve_stream(websocket, ctx.hub, frozenset(ctx.settings.cors_origins))


def mount_static(app: FastAPI, web_dir: Path) -> None:
    """Serve web/ (app.js, style.css) under /static."""
    if web_dir.is_dir():
        app.mount("/static", StaticFiles(directory=web_dir), name="static")

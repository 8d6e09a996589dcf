"""The FastAPI app factory: REST under /api/v1, the stream, the dashboard, guards.

Guards, outermost first: trusted Host header (DNS rebinding), bearer token on every mutating
request (before the body is read), request-size limit, CORS only when origins are configured
(closed by default), and the per-route token dependency (documents the scheme in OpenAPI). Any
unexpected exception becomes a JSON 500 and a log line; the process keeps serving.
"""

from __future__ import annotations

import logging

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.middleware.gzip import GZipMiddleware
from starlette.middleware.trustedhost import TrustedHostMiddleware

from gcs.api import routes_mission_data, routes_missions, routes_vehicles, routes_web
from gcs.api.auth import BearerGuard, check_token_text
from gcs.api.context import ApiContext, ApiSettings
from gcs.api.errors import InternalErrorGuard, method_not_allowed
from gcs.api.limits import BodySizeLimit
from gcs.api.stream import StreamHub
from gcs.services.runtime import GcsRuntime

log = logging.getLogger(__name__)

API_PREFIX = "/api/v1"


def create_app(runtime: GcsRuntime, settings: ApiSettings) -> FastAPI:
    """The ASGI app serving one runtime."""
    app = FastAPI(
        title="swarmgcs control center",
        version="1",
        description="REST mission API of the swarmgcs ground-control station. Mutating "
        "routes need `Authorization: Bearer <token>`. The live stream is the WebSocket "
        f"{API_PREFIX}/stream (documented in gcs/api/stream.py).",
        openapi_url="/openapi.json",
        docs_url="/docs",
        redoc_url=None,
    )
    hub = StreamHub(runtime, stream_hz=settings.stream_hz)
    ctx = ApiContext(runtime=runtime, settings=settings, hub=hub)
    hub.viser_port = lambda: ctx.viser_port
    app.state.ctx = ctx
    app.state.api_token = check_token_text(settings.token, "api token").encode("ascii")
    app.include_router(routes_vehicles.router, prefix=API_PREFIX)
    app.include_router(routes_missions.router, prefix=API_PREFIX)
    app.include_router(routes_mission_data.router, prefix=API_PREFIX)
    app.include_router(routes_web.router)
    routes_web.mount_static(app, settings.web_dir)
    app.add_exception_handler(405, method_not_allowed)
    app.add_middleware(InternalErrorGuard)
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST"],
            allow_headers=["Authorization", "Content-Type"],
        )
    app.add_middleware(GZipMiddleware, minimum_size=4096)  # map layers, tracks: 5-10x smaller
    app.add_middleware(BodySizeLimit, max_body_bytes=settings.max_body_bytes)
    app.add_middleware(BearerGuard, token=settings.token, prefix=f"{API_PREFIX}/")
    app.add_middleware(TrustedHostMiddleware, allowed_hosts=settings.trusted_hosts())
    return app

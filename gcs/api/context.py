"""What every route needs: the runtime, the API settings, the stream hub (one per app)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

from fastapi import Depends, HTTPException, Request, status

from gcs.api.auth import is_loopback
from gcs.api.schemas import VEHICLE_ID_PATTERN
from gcs.api.stream import StreamHub
from gcs.domain.ids import VehicleId
from gcs.resources import web_dir
from gcs.services.missions import Mission
from gcs.services.runtime import GcsRuntime

VEHICLE_ID_RE = re.compile(VEHICLE_ID_PATTERN)
WEB_DIR = web_dir()
LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")


@dataclass(frozen=True)
class ApiSettings:
    """Everything configurable about the HTTP face (defaults: loopback, CORS closed, 1 MiB)."""

    token: str
    host: str = "127.0.0.1"
    port: int = 8080
    cors_origins: tuple[str, ...] = ()
    allowed_hosts: tuple[str, ...] | None = None
    max_body_bytes: int = 1 << 20
    stream_hz: float = 10.0
    inject_token: bool = False
    web_dir: Path = WEB_DIR

    def trusted_hosts(self) -> list[str]:
        """Host headers accepted (defence against DNS rebinding of a loopback service)."""
        if self.allowed_hosts is not None:
            return list(self.allowed_hosts)
        if self.host in ("0.0.0.0", "::", ""):
            return ["*"]
        return sorted({self.host, *LOOPBACK_HOSTS})

    def token_injectable(self) -> bool:
        """Injecting the token into the page is only allowed on a loopback bind."""
        return self.inject_token and is_loopback(self.host)


@dataclass
class ApiContext:
    """Per-app state (app.state.ctx)."""

    runtime: GcsRuntime
    settings: ApiSettings
    hub: StreamHub
    viser_port: int | None = None
    extra: dict[str, object] = field(default_factory=dict)


def get_ctx(request: Request) -> ApiContext:
    """Dependency: the app's context."""
    return request.app.state.ctx


def validation_error(loc: list[str | int], msg: str, value: object = None) -> HTTPException:
    """A 422 in FastAPI's own shape, so clients handle every validation error alike."""
    item: dict[str, object] = {"loc": loc, "msg": msg, "type": "value_error"}
    if value is not None:
        item["input"] = value
    return HTTPException(status.HTTP_422_UNPROCESSABLE_CONTENT, detail=[item])


def parse_vehicle_id(text: str, loc: list[str | int]) -> VehicleId | None:
    """'LINK-SYSID' -> VehicleId; None when well-formed but impossible (sysid 0 or > 255);
    a 422 naming the field when malformed (the schema's pattern catches that first)."""
    if VEHICLE_ID_RE.fullmatch(text) is None:
        raise validation_error(loc, f"vehicle id {text!r} is not 'LINK-SYSID' or 'SYSID'", text)
    try:
        return VehicleId.parse(text)
    except ValueError:
        return None


def known_vehicle(ctx: ApiContext, text: str, loc: list[str | int]) -> VehicleId:
    """A vehicle the control center has seen, else 404 (422 when the id is malformed)."""
    vid = parse_vehicle_id(text, loc)
    if vid is None or ctx.runtime.cc.store.record(vid) is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, detail=f"no vehicle {text!r}")
    return vid


def get_mission(ctx: ApiContext, mission_id: str) -> Mission:
    """The mission, else 404."""
    try:
        return ctx.runtime.missions.get(mission_id)
    except KeyError:
        raise HTTPException(
            status.HTTP_404_NOT_FOUND, detail=f"no mission {mission_id!r}"
        ) from None


Ctx = Annotated[ApiContext, Depends(get_ctx)]

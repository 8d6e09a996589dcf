"""Putting the faces on a GcsRuntime: the 3D view, then the API + dashboard (one place).

Shared by `swarmgcs gcs`, `swarmgcs demo` (through `attach_faces`) and the tests. Everything
binds 127.0.0.1 unless told otherwise.

The API token: `RuntimeOptions.api_token` when given, else read from `token_file`, which is
created (mode 0600) with a fresh token at first start; a new token is printed once. The
dashboard gets it from the URL fragment `#token=...` (never sent to the server), from
sessionStorage, or by asking; `inject_token=True` (refused unless the API is on loopback)
embeds it in the page instead, which is what `swarmgcs demo` does.
"""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass

from gcs.api.app import create_app
from gcs.api.auth import is_loopback, load_or_create_token
from gcs.api.context import ApiSettings
from gcs.api.server import ApiServer
from gcs.services.runtime import GcsRuntime, RuntimeOptions
from gcs.views import Scene3D

log = logging.getLogger(__name__)


@dataclass
class Faces:
    """What start_faces started (None = disabled)."""

    api: ApiServer | None
    scene: Scene3D | None
    token: str | None
    token_created: bool
    token_file: str | None

    @property
    def dashboard_url(self) -> str | None:
        """Dashboard URL (no token in it)."""
        return self.api.url if self.api is not None else None

    @property
    def viser_url(self) -> str | None:
        """3D view URL."""
        if self.scene is None or self.scene.port is None:
            return None
        host = self.scene.host
        return f"http://{f'[{host}]' if ':' in host else host}:{self.scene.port}/"


async def start_faces(
    runtime: GcsRuntime,
    inject_token: bool = False,
    cors_origins: tuple[str, ...] = (),
    allowed_hosts: tuple[str, ...] | None = None,
) -> Faces:
    """Start the 3D view and the API on a started runtime (per runtime.options); stopped with it."""
    opts = runtime.options
    scene = None
    if opts.viser_port is not None:
        host = opts.http[0] if opts.http is not None else "127.0.0.1"
        scene = await Scene3D(runtime, host=host, port=opts.viser_port).start()
        runtime.add_stopper(scene.stop)
    api = None
    token, created, token_file = None, False, None
    if opts.http is not None:
        host, port = opts.http
        if opts.api_token is not None:
            token = opts.api_token
        else:
            token_file = opts.token_file
            token, created = load_or_create_token(token_file)
        if inject_token and not is_loopback(host):
            raise ValueError(f"inject_token refused: the API binds {host}, not loopback")
        settings = ApiSettings(
            token=token,
            host=host,
            port=port,
            cors_origins=tuple(cors_origins),
            allowed_hosts=allowed_hosts,
            inject_token=inject_token,
        )
        app = create_app(runtime, settings)
        app.state.ctx.viser_port = scene.port if scene is not None else None
        api = await ApiServer(app, host, port).start()
        runtime.add_stopper(api.stop)
        if not is_loopback(host):
            log.warning("API bound to %s: reachable beyond this machine (explicit choice)", host)
    return Faces(api, scene, token, created, token_file)


def announce(faces: Faces, out: object = sys.stdout) -> None:
    """Print the URLs, and a newly generated token once."""
    lines = []
    if faces.dashboard_url:
        lines.append(f"dashboard: {faces.dashboard_url}   (OpenAPI: {faces.dashboard_url}docs)")
    if faces.viser_url:
        lines.append(f"3D view:   {faces.viser_url}")
    if faces.token_created and faces.token:
        lines.append(f"API token (generated now, shown once; saved 0600 to {faces.token_file}):")
        lines.append(f"  {faces.token}")
        lines.append(f"  open {faces.dashboard_url}#token={faces.token}")
    elif faces.token_file:
        lines.append(f"API token: in {faces.token_file}")
    if lines:
        print("\n".join(lines), file=out, flush=True)  # type: ignore[call-overload]


async def attach_faces(
    runtime: GcsRuntime, options: RuntimeOptions | None = None
) -> dict[str, str]:
    """`swarmgcs demo`'s hook: start the faces (token injected on loopback); name -> URL."""
    if options is not None and options is not runtime.options:
        runtime.options = options
    http = runtime.options.http
    faces = await start_faces(runtime, inject_token=http is not None and is_loopback(http[0]))
    urls: dict[str, str] = {}
    if faces.dashboard_url:
        urls["dashboard"] = faces.dashboard_url
        urls["API docs"] = faces.dashboard_url + "docs"
    if faces.viser_url:
        urls["3D view"] = faces.viser_url
    if faces.token_file:
        urls["API token"] = faces.token_file
    return urls

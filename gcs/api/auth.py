"""Bearer-token auth for mutating routes, and where the token comes from.

The token is either given (option / config) or generated once into a 0600 file (created with
O_EXCL so two starting processes cannot race each other into different tokens). Requests are
checked with a constant-time compare; anything else is a 401 with `WWW-Authenticate: Bearer`.
"""

from __future__ import annotations

import hmac
import ipaddress
import os
import secrets
import stat
from pathlib import Path

from fastapi import HTTPException, Request, status
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.types import ASGIApp, Receive, Scope, Send

MIN_TOKEN_CHARS = 16


class TokenError(ValueError):
    """An unusable token or token file (message names which and why)."""


def check_token_text(token: str, source: str) -> str:
    """Strip and validate: long enough to be a secret, printable ASCII, no spaces."""
    t = token.strip()
    if len(t) < MIN_TOKEN_CHARS:
        raise TokenError(f"{source}: API token must be >= {MIN_TOKEN_CHARS} characters")
    if not all(33 <= ord(c) < 127 for c in t):
        raise TokenError(f"{source}: API token must be printable ASCII without spaces")
    return t


def load_or_create_token(path: str | os.PathLike[str]) -> tuple[str, bool]:
    """(token, created): read the token file, or create it (mode 0600) with a fresh token."""
    p = Path(path).expanduser()
    try:
        return check_token_text(p.read_text(encoding="ascii"), str(p)), False
    except FileNotFoundError:
        pass
    except UnicodeDecodeError:
        raise TokenError(f"{p}: token file is not ASCII text") from None
    p.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    token = secrets.token_urlsafe(32)
    try:
        fd = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, stat.S_IRUSR | stat.S_IWUSR)
    except FileExistsError:  # another process won the race: use its token
        return check_token_text(p.read_text(encoding="ascii"), str(p)), False
    with os.fdopen(fd, "w", encoding="ascii") as f:
        f.write(token + "\n")
    return token, True


def is_loopback(host: str) -> bool:
    """Whether a bind host is a loopback address (or 'localhost')."""
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class TokenAuth(HTTPBearer):
    """FastAPI dependency: requires `Authorization: Bearer <token>` (constant-time compare).

    A subclass of HTTPBearer so the OpenAPI document declares the security scheme. Stateless:
    the expected token is the app's (`app.state.api_token`, bytes), set by create_app.
    """

    def __init__(self) -> None:
        super().__init__(auto_error=False, scheme_name="bearer", description="the API token")

    async def __call__(self, request: Request) -> None:  # type: ignore[override]
        creds: HTTPAuthorizationCredentials | None = await super().__call__(request)
        expected: bytes = request.app.state.api_token
        supplied = (creds.credentials if creds is not None else "").encode("utf-8", "replace")
        if creds is None or not hmac.compare_digest(supplied, expected):
            raise HTTPException(
                status.HTTP_401_UNAUTHORIZED,
                detail="missing or wrong bearer token (Authorization: Bearer <token>)",
                headers={"WWW-Authenticate": "Bearer"},
            )


require_token = TokenAuth()


UNAUTHORIZED_BODY = b'{"detail":"missing or wrong bearer token (Authorization: Bearer <token>)"}'
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


class BearerGuard:
    """ASGI middleware: every mutating request under `prefix` needs the token, checked before
    the body is read or parsed (so a malformed or huge unauthenticated body is still a 401).

    The per-route TokenAuth dependency stays as documentation (OpenAPI) and defence in depth.
    """

    def __init__(self, app: ASGIApp, token: str, prefix: str = "/api/") -> None:
        self.app = app
        self.expected = b"bearer " + check_token_text(token, "api token").encode("ascii")
        self.prefix = prefix

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (
            scope["type"] == "http"
            and scope["method"] not in SAFE_METHODS
            and scope["path"].startswith(self.prefix)
        ):
            supplied = b""
            for name, value in scope.get("headers", ()):
                if name == b"authorization":
                    supplied = value
                    break
            scheme, _, rest = supplied.partition(b" ")
            if not hmac.compare_digest(scheme.lower() + b" " + rest.strip(), self.expected):
                await send(
                    {
                        "type": "http.response.start",
                        "status": 401,
                        "headers": [
                            (b"content-type", b"application/json"),
                            (b"content-length", str(len(UNAUTHORIZED_BODY)).encode()),
                            (b"www-authenticate", b"Bearer"),
                        ],
                    }
                )
                await send({"type": "http.response.body", "body": UNAUTHORIZED_BODY})
                return
        await self.app(scope, receive, send)

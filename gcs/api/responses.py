"""Documented error responses (the OpenAPI lists every status a route can answer)."""

from __future__ import annotations

from typing import Any

from gcs.api.schemas import ErrorOut


def _e(description: str) -> dict[str, Any]:
    return {"model": ErrorOut, "description": description}


E400 = {400: _e("the body is not JSON (or not UTF-8)")}
E401 = {401: _e("missing or wrong bearer token")}
E404 = {404: _e("unknown id")}
E409 = {409: _e("not allowed in the mission's state")}
E413 = {413: _e("request body too large")}
BODY = {**E400, **E413}

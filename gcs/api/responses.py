"""Documented error responses (the OpenAPI lists every status a route can answer)."""

from __future__ import annotations

from typing import Any

from gcs.api.schemas import ErrorOut

Responses = dict[int | str, dict[str, Any]]


def _e(status: int, description: str) -> Responses:
    return {status: {"model": ErrorOut, "description": description}}


E400 = _e(400, "the body is not JSON (or not UTF-8)")
E401 = _e(401, "missing or wrong bearer token")
E404 = _e(404, "unknown id")
E409 = _e(409, "not allowed in the mission's state")
E413 = _e(413, "request body too large")
BODY: Responses = {**E400, **E413}

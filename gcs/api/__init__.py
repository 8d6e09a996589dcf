"""REST mission API, WebSocket stream and dashboard server (FastAPI on uvicorn, in-loop)."""

from gcs.api.app import API_PREFIX, create_app
from gcs.api.auth import load_or_create_token
from gcs.api.context import ApiSettings
from gcs.api.server import ApiServer

__all__ = ["API_PREFIX", "ApiServer", "ApiSettings", "create_app", "load_or_create_token"]

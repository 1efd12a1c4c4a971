"""The web designer's server (``pedalpath serve``): FastAPI app factory, job pool and page."""

from __future__ import annotations

from pedalpath.server.app import create_app
from pedalpath.server.settings import Settings

__all__ = ["Settings", "create_app"]

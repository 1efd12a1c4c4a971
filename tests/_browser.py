"""What the Chromium page tests share: Debian's browser, its flags, and the app served over
loopback by uvicorn in a thread (one server per test module)."""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def need_browser() -> None:
    """Skip without Debian's Chromium (fail under CI, where the browser tests must run)."""
    if not CHROMIUM.exists():
        if os.environ.get("CI") == "true":
            pytest.fail("/usr/bin/chromium is missing (CI=true: the browser test must run)")
        pytest.skip("/usr/bin/chromium is not installed")


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    """``pedalpath serve``'s app (2 check workers) on a free loopback port."""
    import uvicorn

    from pedalpath.server import Settings, create_app

    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(64)
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(create_app(Settings(workers=2)), log_level="warning"))
    t = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    t.start()
    t0 = time.monotonic()
    while not server.started:
        assert time.monotonic() - t0 < 30, "uvicorn did not start"
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}/"
    server.should_exit = True
    t.join(10)
    sock.close()

"""One headless Chromium per test session (Debian's /usr/bin/chromium, driven by playwright).

Flags: software WebGL (SwiftShader) and no background traffic.
Never `playwright install`: the browser is the distribution's.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator

import pytest

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture(scope="package")
def browser() -> Iterator[object]:
    # Package scope, not session: Playwright's sync API keeps an asyncio loop running in the
    # main thread while it is alive, and every later asyncio test in the session would fail
    # with "Cannot run the event loop while another loop is running".
    if shutil.which(CHROMIUM) is None:
        pytest.fail("Debian chromium is not installed: run the suite with `bash tests/run.sh`")
    from playwright.sync_api import sync_playwright

    pw = sync_playwright().start()
    try:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
        try:
            yield b
        finally:
            b.close()
    finally:
        pw.stop()

"""The dashboard's JavaScript unit tests (tests/browser/js/*.test.js), run in real Chromium.

A small static server on a free 127.0.0.1 port serves web/ and the test files (with the
dashboard's Content-Security-Policy on the test page, so the modules are tested under the rules
they run under), plus JSON fixtures computed here from the Python code the JavaScript must
agree with (the colour map). The page imports every test file, runs its tests and leaves the
results in window.jsTests; there is one pytest test per file, failing with the names and
errors of the JS tests that failed.
"""

from __future__ import annotations

import json
import mimetypes
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gcs.api.routes_web import PAGE_CSP
from gcs.views.colormap import VIRIDIS_ANCHORS, colorize

pytestmark = pytest.mark.browser

REPO = Path(__file__).resolve().parents[2]
JS_DIR = Path(__file__).resolve().parent / "js"
TEST_FILES = sorted(p.name for p in JS_DIR.glob("*.test.js"))
PROBE_PREFIX = "/tests/browser/js/_probe/"
TYPES = {".js": "text/javascript; charset=utf-8", ".html": "text/html; charset=utf-8"}


def fixtures() -> dict[str, Any]:
    """Known answers from the Python side, served as /fixtures/<name>.json."""
    return {
        "colormap": {
            "anchors": VIRIDIS_ANCHORS.astype(int).tolist(),
            "lut": colorize(np.arange(256) / 255.0, 0.0, 1.0).tolist(),
        }
    }


class _Handler(BaseHTTPRequestHandler):
    fixtures: dict[str, Any] = {}
    # URL prefix -> directory served under it, longest prefix first (nothing else is reachable)
    roots: dict[str, Path] = {}

    def do_GET(self) -> None:
        path = self.path.split("?", 1)[0]
        if path.startswith("/fixtures/") and path.endswith(".json"):
            name = path[len("/fixtures/") : -len(".json")]
            if name in self.fixtures:
                self._send(200, json.dumps(self.fixtures[name]).encode(), "application/json")
                return
        for prefix, root in self.roots.items():
            if path.startswith(prefix):
                file = (root / path[len(prefix) :]).resolve()
                if file.is_file() and file.is_relative_to(root):
                    ctype = TYPES.get(file.suffix) or mimetypes.guess_type(file.name)[0]
                    self._send(200, file.read_bytes(), ctype or "application/octet-stream")
                    return
        self._send(404, b"not found", "text/plain")

    def _send(self, status: int, body: bytes, ctype: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        if ctype.startswith("text/html"):
            self.send_header("Content-Security-Policy", PAGE_CSP)
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, format: str, *args: object) -> None:
        pass  # quiet: a failing test reports what matters


@pytest.fixture(scope="module")
def probe_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where test_a_failing_js_test_fails writes its probe (served as js/_probe/)."""
    return tmp_path_factory.mktemp("js_probe")


@pytest.fixture(scope="module")
def js_server(probe_dir: Path) -> Iterator[str]:
    roots = {PROBE_PREFIX: probe_dir, "/web/": REPO / "web", "/tests/browser/js/": JS_DIR}
    handler = type("Handler", (_Handler,), {"fixtures": fixtures(), "roots": roots})
    server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True, name="js-units")
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def run_js_tests(browser, base_url: str, files: list[str]) -> tuple[list[dict], list[str]]:
    """Open the test page on `files`; (results, page errors and console errors)."""
    ctx = browser.new_context(viewport={"width": 800, "height": 600})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    page.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
    try:
        page.goto(f"{base_url}/tests/browser/js/index.html?files={','.join(files)}")
        deadline = time.monotonic() + 10.0
        while not page.evaluate("() => Boolean(window.jsTests)"):
            if time.monotonic() > deadline:
                raise AssertionError(f"the JS test runner did not start: {errors}")
            time.sleep(0.05)
        results = page.evaluate("() => window.jsTests.done")
    finally:
        ctx.close()
    return results, errors


@pytest.fixture(scope="module")
def js_results(browser, js_server: str) -> dict[str, Any]:
    results, errors = run_js_tests(browser, js_server, TEST_FILES)
    by_file: dict[str, list[dict]] = {f: [] for f in TEST_FILES}
    for r in results:
        by_file.setdefault(r["file"], []).append(r)
    return {"by_file": by_file, "errors": errors}


def test_js_test_files_exist() -> None:
    assert len(TEST_FILES) >= 10, TEST_FILES


@pytest.mark.parametrize("file", TEST_FILES)
def test_js(js_results: dict[str, Any], file: str) -> None:
    results = js_results["by_file"][file]
    assert results, f"{file} registered no tests"
    failed = [r for r in results if not r["ok"]]
    report = "\n\n".join(f"{file} :: {r['name']}\n{r['error']}" for r in failed)
    assert not failed, f"{len(failed)} of {len(results)} JS tests failed:\n\n{report}"


def test_js_page_had_no_errors(js_results: dict[str, Any]) -> None:
    assert not js_results["errors"], js_results["errors"]


def test_a_failing_js_test_fails(browser, js_server: str, probe_dir: Path) -> None:
    """The runner reports a failing assertion and a file that does not load, by name."""
    (probe_dir / "failing.test.js").write_text(
        'import { eq, test } from "../harness.js";\n'
        'test("passes", () => eq(1, 1));\n'
        'test("fails on purpose", () => eq(1, 2, "one is two"));\n',
        encoding="utf-8",
    )
    probe = "_probe/failing.test.js"
    results, _ = run_js_tests(browser, js_server, [probe, "_probe/missing.test.js"])
    outcome = {(r["file"], r["name"]): r for r in results}
    assert outcome[(probe, "passes")]["ok"]
    failing = outcome[(probe, "fails on purpose")]
    assert not failing["ok"] and "one is two: expected 2, got 1" in failing["error"]
    assert not outcome[("_probe/missing.test.js", "(import)")]["ok"]

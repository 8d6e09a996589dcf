"""`swarmgcs gcs` as a process: --http/--viser-port, the token printed once, clean SIGTERM."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx

from gcs.apps.gcs import add_gcs_arguments
from tests.conftest import free_tcp_port


def _has_option(name: str) -> bool:
    import argparse

    p = argparse.ArgumentParser()
    add_gcs_arguments(p)
    return any(name in a.option_strings for a in p._actions)


def _start(tmp_path: Path, http_port: int) -> subprocess.Popen[str]:
    args = [
        sys.executable, "-m", "gcs.apps.cli", "gcs", "heterogeneous",
        "--listen", "127.0.0.1:0", "--http", f"127.0.0.1:{http_port}", "--viser-port", "0",
        "--token-file", str(tmp_path / "api.token"), "--log-level", "WARNING",
    ]  # fmt: skip
    if _has_option("--no-data"):
        args.append("--no-data")
    env = dict(os.environ, PYTHONUNBUFFERED="1", HOME=str(tmp_path))
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env)  # fmt: skip


class _Output:
    """Collects a process's stdout on a thread (readline blocks; the test must not)."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self.text = ""
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._pump, args=(proc,), daemon=True)
        self._thread.start()

    def _pump(self, proc: subprocess.Popen[str]) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            with self._lock:
                self.text += line

    def wait_for(self, pattern: str, timeout_s: float = 20.0) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if re.search(pattern, self.text):
                    return self.text
            time.sleep(0.05)
        raise AssertionError(f"no {pattern!r} in output:\n{self.text}")

    def join(self) -> str:
        self._thread.join(15)
        return self.text


def _stop(proc: subprocess.Popen[str]) -> None:
    proc.send_signal(signal.SIGTERM)
    proc.wait(15)


def test_gcs_command_serves_api_and_prints_token_once(tmp_path: Path) -> None:
    port = free_tcp_port()
    proc = _start(tmp_path, port)
    output = _Output(proc)
    try:
        out = output.wait_for(r"3D view:\s+http://127\.0\.0\.1:\d+/[\s\S]*open http\S+#token=")
        token = re.search(r"#token=(\S+)", out).group(1)  # type: ignore[union-attr]
        assert (tmp_path / "api.token").read_text().strip() == token
        assert (tmp_path / "api.token").stat().st_mode & 0o777 == 0o600
        assert f"dashboard: http://127.0.0.1:{port}/" in out
        base = f"http://127.0.0.1:{port}"
        h = httpx.get(f"{base}/api/v1/health").json()
        assert h["status"] == "ok" and h["viser_port"] is not None
        assert httpx.post(f"{base}/api/v1/missions", json={"scenario": "search"}).status_code == 401
        r = httpx.post(
            f"{base}/api/v1/missions",
            json={"scenario": "search"},
            headers={"Authorization": f"Bearer {token}"},
        )
        assert r.status_code == 201
        viser = httpx.get(f"http://127.0.0.1:{h['viser_port']}/")
        assert viser.status_code == 200 and "<html" in viser.text.lower()
    finally:
        _stop(proc)
    assert proc.returncode == 0
    # second start: same token, not printed again
    proc = _start(tmp_path, port)
    output = _Output(proc)
    try:
        out = output.wait_for(r"API token: in ")
        assert token not in out
    finally:
        _stop(proc)
    assert proc.returncode == 0


def test_gcs_command_port_taken_is_one_line_exit_1(tmp_path: Path) -> None:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        proc = _start(tmp_path, port)
        out, _ = proc.communicate(timeout=20)
    assert proc.returncode == 1
    assert f"cannot listen on 127.0.0.1:{port}" in out
    assert "Traceback" not in out

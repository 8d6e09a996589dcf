"""`pip install .` (not editable) into a fresh virtual environment works from any directory: the
wheel carries the dashboard and the shipped scenarios, and a folder named like a scenario in the
current directory does not shadow it.

Builds the wheel with uv, installs it with the locked dependencies (requirements/lock.txt, from
uv's download cache) into a new venv, and runs the installed `swarmgcs` from an empty directory.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from tests.conftest import free_tcp_port

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _run(args: list[str], cwd: Path, timeout: float = 300.0) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    proc = subprocess.run(
        args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    assert proc.returncode == 0, f"{args}: {proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    return proc.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A fresh venv with the wheel of this checkout installed; returns its bin/ directory."""
    uv = shutil.which("uv")
    if uv is None:
        pytest.fail("uv is not on PATH: run the suite with `bash tests/run.sh`")
    base = tmp_path_factory.mktemp("pkg")
    dist = base / "dist"
    _run([uv, "build", "--wheel", "--out-dir", str(dist), str(ROOT)], base)
    wheel = next(dist.glob("swarmgcs-*.whl"))
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], base)
    py = venv / "bin" / "python"
    lock = ROOT / "requirements" / "lock.txt"
    _run([uv, "pip", "install", "-q", "--python", str(py), "-c", str(lock), str(wheel)], base)
    return venv / "bin"


def test_installed_package_runs_a_shipped_scenario_from_anywhere(
    installed: Path, tmp_path: Path
) -> None:
    (tmp_path / "search").mkdir()  # a folder named like the scenario must not shadow it
    out = _run(
        [str(installed / "swarmgcs"), "run", "search", "--engine", "direct",
         "--duration", "120", "--no-figures", "--out", str(tmp_path / "out")],
        tmp_path,
    )  # fmt: skip
    assert "wrote" in out
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    assert results["scenario"] == "search"
    where = _run(
        [str(installed / "python"), "-c", "import gcs, gcs.resources as r; "
         "print(gcs.__file__); print(r.web_dir()); print(r.scenario_dir())"],
        tmp_path,
    ).split()  # fmt: skip
    assert all("site-packages" in w for w in where), where
    assert str(ROOT) not in " ".join(where)


def test_installed_package_serves_the_dashboard(installed: Path, tmp_path: Path) -> None:
    port = free_tcp_port()
    args = [
        str(installed / "swarmgcs"), "gcs", "heterogeneous", "--listen", "127.0.0.1:0",
        "--http", f"127.0.0.1:{port}", "--no-viser", "--no-data",
        "--token-file", str(tmp_path / "token"), "--log-level", "WARNING",
    ]  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    proc = subprocess.Popen(args, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.STDOUT)  # fmt: skip
    base = f"http://127.0.0.1:{port}"
    try:
        page = ""
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not page:
            try:
                with urllib.request.urlopen(f"{base}/", timeout=2) as r:
                    page = r.read().decode()
            except OSError:
                time.sleep(0.2)
        assert "<html" in page.lower()
        assets = re.findall(r'(?:src|href)="(static/[^"]+)"', page)
        assert any(a.endswith(".js") for a in assets) and any(a.endswith(".css") for a in assets)
        for asset in assets:
            with urllib.request.urlopen(f"{base}/{asset}", timeout=5) as r:
                assert r.status == 200 and r.read(), asset
        with urllib.request.urlopen(f"{base}/api/v1/scenarios", timeout=5) as r:
            names = {s["name"] for s in json.loads(r.read())["scenarios"]}
        assert {"heterogeneous", "search"} <= names
    finally:
        proc.terminate()
        proc.wait(15)

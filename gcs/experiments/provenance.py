"""What produced an experiment's numbers: code version (package + git commit), machine, CPU.

Recorded in experiment.json when the sweep runs (the report shows it); every field degrades
to "unknown" rather than failing, since an installed wheel has no git checkout.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

_REPO = Path(__file__).resolve().parents[2]


def package_version() -> str:
    """The installed swarmgcs version, else the checkout's pyproject version."""
    try:
        from importlib.metadata import version

        return version("swarmgcs")
    except Exception:  # not installed (a bare checkout on PYTHONPATH)
        pyproject = _REPO / "pyproject.toml"
        if pyproject.is_file():
            import tomllib

            try:
                return str(tomllib.loads(pyproject.read_text())["project"]["version"])
            except (KeyError, tomllib.TOMLDecodeError):
                pass
    return "unknown"


def git_commit(repo: Path = _REPO) -> dict[str, Any]:
    """{"commit": sha or None, "dirty": bool or None} of the checkout this code runs from."""

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(
                ["git", "-C", str(repo), *args],
                capture_output=True,
                text=True,
                timeout=10,
                check=True,
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip()

    sha = git("rev-parse", "HEAD")
    if not sha:
        return {"commit": None, "dirty": None, "branch": None}
    status = git("status", "--porcelain", "--untracked-files=no")
    return {
        "commit": sha,
        "dirty": bool(status) if status is not None else None,
        "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
    }


def cpu_model() -> str:
    """The CPU model name (lscpu's "Model name"), else platform.processor()."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def provenance() -> dict[str, Any]:
    """Everything above plus the interpreter and core count."""
    import numpy

    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 0
    return {
        "package": "swarmgcs",
        "version": package_version(),
        **git_commit(),
        "cpu_model": cpu_model(),
        "cores": cores,
        "python": sys.version.split()[0],
        "numpy": numpy.__version__,
        "platform": platform.platform(),
    }

"""Where the files swarmgcs ships live: the dashboard (web/) and the scenarios and experiment
definitions (config/). An installed package carries them as gcs/_shipped/ (see setup.py); a
source checkout or an editable install uses the repository's own folders. Nothing depends on
the current directory."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def shipped_dir(name: str) -> Path:
    """The shipped folder `web` or `config` (FileNotFoundError naming both places looked in)."""
    installed = _PACKAGE / "_shipped" / name
    if installed.is_dir():
        return installed
    checkout = _PACKAGE.parent / name
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"swarmgcs's {name}/ is neither at {installed} nor at {checkout}")


def web_dir() -> Path:
    """The dashboard's files."""
    return shipped_dir("web")


def scenario_dir() -> Path:
    """The shipped scenarios (config/scenarios/*.toml)."""
    return shipped_dir("config") / "scenarios"


def experiment_dir() -> Path:
    """The shipped experiment definitions (config/experiments/*.toml)."""
    return shipped_dir("config") / "experiments"

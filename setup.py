"""Packaging glue pyproject.toml cannot express: the dashboard (web/) and the shipped scenarios
and experiments (config/) live at the repository root, but an installed swarmgcs must carry
them. They are mapped into the wheel as gcs/_shipped/web and gcs/_shipped/config, where
gcs/resources.py finds them (a source checkout uses the root folders directly)."""

from pathlib import Path

from setuptools import find_packages, setup

ROOT = Path(__file__).parent
SHIPPED = {"gcs._shipped.web": "web", "gcs._shipped.config": "config"}


def data_packages() -> dict[str, str]:
    """Every folder under web/ and config/ as a data package (so nested files are included)."""
    out: dict[str, str] = {}
    for pkg, folder in SHIPPED.items():
        for d in [ROOT / folder, *sorted(p for p in (ROOT / folder).rglob("*") if p.is_dir())]:
            rel = d.relative_to(ROOT / folder)
            name = ".".join([pkg, *rel.parts])
            out[name] = str(Path(folder, rel))
    return out


DATA = data_packages()
setup(
    packages=find_packages(include=["gcs", "gcs.*", "vehicles_sim", "vehicles_sim.*"]) + list(DATA),
    package_dir=DATA,
    package_data={"gcs": ["link/dialect/*.xml"], **{name: ["*"] for name in DATA}},
)

"""Regenerate swarmgcs.py from swarmgcs.xml with pymavlink's mavgen (MAVLink 2, Python 3).

The generated module is committed so installs need no code generation; a unit test checks it
matches a fresh generation.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from pymavlink.dialects import v20
from pymavlink.generator import mavgen

HERE = Path(__file__).resolve().parent
XML = HERE / "swarmgcs.xml"
OUT = HERE / "swarmgcs.py"


def generate(out_path: Path = OUT) -> Path:
    """Generate the Python dialect module into out_path (includes resolved from pymavlink)."""
    std = Path(v20.__file__).resolve().parent
    with tempfile.TemporaryDirectory() as tmp:
        tmp_dir = Path(tmp)
        for name in ("common.xml", "standard.xml", "minimal.xml"):
            shutil.copy(std / name, tmp_dir / name)
        shutil.copy(XML, tmp_dir / XML.name)
        opts = mavgen.Opts(
            output=str(tmp_dir / "swarmgcs"),
            wire_protocol="2.0",
            language="Python3",
            validate=True,
            strict_units=False,
        )
        if not mavgen.mavgen(opts, [str(tmp_dir / XML.name)]):
            raise RuntimeError("mavgen failed")
        shutil.copy(tmp_dir / "swarmgcs.py", out_path)
    return out_path


if __name__ == "__main__":
    print(generate())

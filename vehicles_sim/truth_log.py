"""Ground truth to a JSON-lines file, for scoring a MAVLink run after the fact.

The control center must never see truth; the engine that scores a finished mission may.
Every `period_s` of simulated time one line: {"t_s", "uav_pos_ned_m", "ugv_pos_ned_m",
"uav_mode", "ugv_mode" (PX4 custom_mode words), "targets_ne_m", "violations"}; a first
header line names the targets.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

import numpy as np


class TruthLog:
    """A runner step hook: call it with the simulated time after every physics step."""

    def __init__(self, runner: Any, path: str | Path, period_s: float = 1.0) -> None:
        self.runner = runner
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.period_s = period_s
        self._fh: IO[str] | None = open(self.path, "w", encoding="utf-8")  # noqa: SIM115
        self._next_s = 0.0
        search = getattr(runner, "search", None)
        header: dict[str, Any] = {"header": True, "time_scale": runner.time_scale}
        if search is not None:
            header["target_ids"] = list(search.world.target_ids)
        self._write(header)

    def _write(self, doc: dict[str, Any]) -> None:
        if self._fh is not None:
            self._fh.write(json.dumps(doc) + "\n")
            self._fh.flush()

    def __call__(self, t_s: float) -> None:
        if t_s + 1e-9 < self._next_s:
            return
        self._next_s += self.period_s
        doc: dict[str, Any] = {"t_s": round(t_s, 4)}
        for kind, rt in self.runner.kinds.items():
            doc[f"{kind}_pos_ned_m"] = np.round(rt.fleet.position_ned_m(), 2).tolist()
            doc[f"{kind}_mode"] = [int(m) for m in rt.fleet.mode]
        search = getattr(self.runner, "search", None)
        if search is not None:
            doc["targets_ne_m"] = np.round(search.world.target_positions_ne_m(), 2).tolist()
            doc["violations"] = search.violations.astype(int).tolist()
        self._write(doc)

    def close(self) -> None:
        """Flush and close."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def read_truth(path: str | Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """(header, rows) of a truth log.

    The simulator may be appending while this reads: a last line without its newline is a
    write in progress and is left for the next read.
    """
    header: dict[str, Any] = {}
    rows = []
    text = Path(path).read_text(encoding="utf-8")
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    for line in text.splitlines():
        if not line.strip():
            continue
        doc = json.loads(line)
        if doc.get("header"):
            header = doc
        else:
            rows.append(doc)
    return header, rows

"""A truth source for the dashboard's "true targets" overlay: the tail of the simulator's log.

`swarmgcs sim --truth-log PATH` writes one JSON line per simulated second (vehicles_sim/
truth_log.py). In a simulated deployment the runtime's `truth` may be set to a TruthLogTail of
that file; the overlay is shown only when the operator asks, and nothing in the control
center's planning reads it. A real deployment has no truth source (the API answers 404).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

TAIL_BYTES = 64 * 1024


class TruthLogTail:
    """Callable: the newest target positions in a truth log, [{'id', 'pos_ne_m'}]."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._ids: list[str] | None = None

    def _target_ids(self) -> list[str]:
        if self._ids is None:
            try:
                with self.path.open(encoding="utf-8") as f:
                    header = json.loads(f.readline() or "{}")
            except (OSError, ValueError):
                return []
            self._ids = [str(i) for i in header.get("target_ids", [])]
        return self._ids

    def _last_row(self) -> dict[str, Any] | None:
        try:
            with self.path.open("rb") as f:
                f.seek(0, os.SEEK_END)
                size = f.tell()
                f.seek(max(0, size - TAIL_BYTES))
                lines = f.read().splitlines()
        except OSError:
            return None
        for raw in reversed(lines):  # the last line may be half-written: take the last whole one
            try:
                row = json.loads(raw)
            except ValueError:
                continue
            if isinstance(row, dict) and "targets_ne_m" in row:
                return row
        return None

    def __call__(self) -> list[dict[str, Any]]:
        row = self._last_row()
        if row is None:
            return []
        ids = self._target_ids()
        out = []
        for k, pos in enumerate(row.get("targets_ne_m") or []):
            tid = ids[k] if k < len(ids) else f"target{k + 1}"
            out.append({"id": tid, "pos_ne_m": pos, "t_s": row.get("t_s")})
        return out

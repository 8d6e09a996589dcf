"""Program and planner output (numpy scalars and arrays, NaN) as plain JSON-ready data.

One converter for every place data leaves the process: the REST API and the stream (strict
JSON: a non-finite float becomes null, so NaN never reaches a browser), results.json (the
same), and the mission database, which keeps NaN and infinities (Python's JSON extension) so
a crashed mission's samples come back exactly as they were recorded.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np


def finite(x: Any, digits: int | None = None) -> float | None:
    """A float, or None when missing or not finite; optionally rounded."""
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    if not math.isfinite(v):
        return None
    return round(v, digits) if digits is not None else v


def jsonable(obj: Any, keep_nonfinite: bool = False) -> Any:
    """Deep copy with numpy types unwrapped; non-finite floats -> None unless kept; anything
    else that JSON cannot carry -> its str()."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v, keep_nonfinite) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist(), keep_nonfinite)
    if isinstance(obj, (list, tuple)):
        return [jsonable(v, keep_nonfinite) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if keep_nonfinite else finite(obj)
    if obj is None or isinstance(obj, str):
        return obj
    return str(obj)

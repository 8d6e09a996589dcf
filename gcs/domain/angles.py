"""Angle conventions shared by every planner and vehicle model: one wrap, radians."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def wrap_pi(angle_rad: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles to [-pi, pi)."""
    a = np.asarray(angle_rad, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi

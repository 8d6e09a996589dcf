"""UAV centre buffer (6.2.5.3): the UGV group centre as last reported, predicted forward to now.

FOLLOW_TARGET messages arrive late and out of order; the vehicle uses the newest one *by its
timestamp* (vehicle time of the centre), not by arrival, and extrapolates it at its velocity. Only
the newest matters for that rule, so each UAV keeps it plus a count of messages taken.
Beyond `timeout_s` of age the prediction is frozen (no unbounded extrapolation).
"""

from __future__ import annotations

import numpy as np

from vehicles_sim.dynamics.uav import fast_clip


class CentreBuffer:
    """Newest centre per UAV: stamp (s), NED position (m) and velocity (m/s)."""

    def __init__(self, n_vehicles: int) -> None:
        self.stamp_s = np.full(n_vehicles, -np.inf)
        self.pos_ned_m = np.zeros((n_vehicles, 3))
        self.vel_ned_m_s = np.zeros((n_vehicles, 3))
        self.accepted = np.zeros(n_vehicles, dtype=np.int64)
        self.stale_dropped = np.zeros(n_vehicles, dtype=np.int64)

    def offer(self, i: int, stamp_s: float, pos_ned_m: np.ndarray, vel_ned_m_s: np.ndarray) -> bool:
        """Take a centre for UAV i if it is newer than the one held; False if it was older."""
        if stamp_s <= self.stamp_s[i]:
            self.stale_dropped[i] += 1
            return False
        self.stamp_s[i] = stamp_s
        self.pos_ned_m[i] = pos_ned_m
        self.vel_ned_m_s[i] = vel_ned_m_s
        self.accepted[i] += 1
        return True

    def age_s(self, t_s: float) -> np.ndarray:
        """Age of each UAV's newest centre (inf where none)."""
        return t_s - self.stamp_s

    def fresh(self, t_s: float, timeout_s: np.ndarray) -> np.ndarray:
        """UAVs whose newest centre is at most `timeout_s` old."""
        return self.age_s(t_s) <= timeout_s

    def predict(self, t_s: float, timeout_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(position, velocity) extrapolated to t_s, the horizon capped at `timeout_s`."""
        age = fast_clip(self.age_s(t_s), 0.0, timeout_s)
        age = np.where(np.isfinite(age), age, 0.0)
        return self.pos_ned_m + self.vel_ned_m_s * age[:, None], self.vel_ned_m_s

"""Smith-predictor state prediction for the UAVs' guidance loop over a delayed network.

The UAV guidance (uav_guidance) closes its loop through the control center: a state is already
d_up old when it arrives, and the command computed from it acts d_down later. Guiding from the
received state makes the UAVs respond a whole round trip late, and their orbits over the UGVs
widen with the delay (1.28 r_circle at 0 s, 2.3 r_circle at 3 s each way). Instead each state is
carried forward from its stamp to the time the new command will take effect, through a model of
the UAV's velocity-vector autopilot (6.23 read as first-order tracking of (v, gamma, chi), rate
and turn-radius limited) driven by the commands already sent and still in flight. The model uses
only the airframe's published limits and gains (scenario config), never the simulator's state.

State rows are [v, gamma, chi, north, east, down] as in uav_guidance.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.vehicles import G_M_S2, UavAirframe
from gcs.domain.angles import wrap_pi

Array = NDArray[np.float64]


@dataclass(frozen=True)
class UavModel:
    """The autopilot's response as the control center models it (one airframe type)."""

    omega_v_1_s: float
    omega_gamma_1_s: float
    omega_chi_1_s: float
    chi_rate_max_rad_s: float
    gamma_rate_max_rad_s: float
    turn_rate_load_m_s2: float  # g n_max sin(bank_max): |chi_dot| <= this / (v cos gamma)
    turn_radius_min_m: float | None
    v_min_m_s: float
    v_max_m_s: float
    gamma_max_rad: float

    @classmethod
    def from_airframe(cls, a: UavAirframe) -> UavModel:
        """From the scenario's UAV airframe."""
        return cls(
            omega_v_1_s=a.omega_v_1_s,
            omega_gamma_1_s=a.omega_gamma_1_s,
            omega_chi_1_s=a.omega_chi_1_s,
            chi_rate_max_rad_s=a.chi_rate_max_rad_s,
            gamma_rate_max_rad_s=a.gamma_rate_max_rad_s,
            turn_rate_load_m_s2=G_M_S2 * a.load_factor_max * np.sin(np.deg2rad(a.bank_max_deg)),
            turn_radius_min_m=a.turn_radius_min_m,
            v_min_m_s=a.v_min_m_s,
            v_max_m_s=a.v_max_m_s,
            gamma_max_rad=float(np.deg2rad(a.flight_path_max_deg)),
        )


class CommandHistory:
    """The last `capacity` commands sent to each UAV: send time and (v, gamma, chi)."""

    def __init__(self, capacity: int = 128) -> None:
        if capacity < 1:
            raise ValueError(f"capacity: need >= 1 command, got {capacity}")
        self.capacity = capacity
        self._t: dict[int, Array] = {}
        self._cmd: dict[int, Array] = {}
        self._n: dict[int, int] = {}

    def record(self, ids: NDArray[np.int64], t_s: float, cmd: Array) -> None:
        """Commands cmd (M, 3) [v, gamma, chi] sent to UAVs ids (M,) at mission time t_s."""
        for row, uid in enumerate(ids.tolist()):
            t, c = self._t.get(uid), self._cmd.get(uid)
            if t is None or c is None:
                t = np.full(self.capacity, np.inf)
                c = np.zeros((self.capacity, 3))
                self._t[uid], self._cmd[uid], self._n[uid] = t, c, 0
            n = self._n[uid]
            if n == self.capacity:  # drop the oldest
                t[:-1], c[:-1] = t[1:].copy(), c[1:].copy()
                n -= 1
            t[n], c[n] = t_s, cmd[row]
            self._n[uid] = n + 1

    def arrays(self, ids: NDArray[np.int64]) -> tuple[Array, Array]:
        """Send times (M, K) ascending (unused slots +inf) and commands (M, K, 3)."""
        t = np.full((len(ids), self.capacity), np.inf)
        c = np.zeros((len(ids), self.capacity, 3))
        for row, uid in enumerate(ids.tolist()):
            if uid in self._t:
                t[row], c[row] = self._t[uid], self._cmd[uid]
        return t, c


def predict_states(
    state: Array,
    t0_s: Array,
    t1_s: Array,
    cmd_t_s: Array,
    cmd: Array,
    downlink_s: Array,
    model: UavModel,
    max_step_s: float = 0.1,
) -> Array:
    """UAV states (M, 6) carried from their stamps t0_s (M,) to t1_s (M,).

    A command sent at cmd_t_s[m, k] acts from cmd_t_s[m, k] + downlink_s[m] on; before the first
    known command acts, the UAV is taken to hold its speed, flight-path angle and heading.
    Every UAV integrates the same number of equal sub-steps (no longer than max_step_s for the
    longest interval), so the whole fleet advances in one vectorized loop. Where t1 <= t0 the
    state is returned unchanged.
    """
    x = np.array(state, dtype=float, copy=True)
    span = np.maximum(np.asarray(t1_s, dtype=float) - np.asarray(t0_s, dtype=float), 0.0)
    if x.size == 0 or not np.any(span > 0.0):
        return x
    steps = int(np.ceil(float(span.max()) / max_step_s))
    h = span / steps
    acts = cmd_t_s + np.asarray(downlink_s, dtype=float)[:, None]  # (M, K) when each acts
    rows = np.arange(len(x))
    hold = x[:, :3].copy()
    for i in range(steps):
        tau = t0_s + (i + 0.5) * h  # mid-step vehicle time
        k = np.sum(acts <= tau[:, None], axis=1) - 1
        c = np.where((k >= 0)[:, None], cmd[rows, np.maximum(k, 0)], hold)
        v_c = np.clip(c[:, 0], model.v_min_m_s, model.v_max_m_s)
        g_c = np.clip(c[:, 1], -model.gamma_max_rad, model.gamma_max_rad)
        v, gamma, chi = x[:, 0], x[:, 1], x[:, 2]
        vh = np.maximum(v * np.cos(gamma), 1.0)
        chi_lim = np.minimum(model.chi_rate_max_rad_s, model.turn_rate_load_m_s2 / vh)
        if model.turn_radius_min_m is not None:
            chi_lim = np.minimum(chi_lim, vh / model.turn_radius_min_m)
        v_dot = model.omega_v_1_s * (v_c - v)
        g_dot = np.clip(
            model.omega_gamma_1_s * (g_c - gamma),
            -model.gamma_rate_max_rad_s,
            model.gamma_rate_max_rad_s,
        )
        chi_dot = np.clip(model.omega_chi_1_s * wrap_pi(c[:, 2] - chi), -chi_lim, chi_lim)
        # midpoint rule for the position: the velocity at the middle of the sub-step
        vm, gm, cm = v + 0.5 * h * v_dot, gamma + 0.5 * h * g_dot, chi + 0.5 * h * chi_dot
        x[:, 3] += h * vm * np.cos(gm) * np.cos(cm)
        x[:, 4] += h * vm * np.cos(gm) * np.sin(cm)
        x[:, 5] -= h * vm * np.sin(gm)
        x[:, 0] = v + h * v_dot
        x[:, 1] = gamma + h * g_dot
        x[:, 2] = wrap_pi(chi + h * chi_dot)
    return x


class LatencyEstimator:
    """Per vehicle, the one-way latency of its telemetry: median age at first sight.

    The guidance loop sees each new state within one of its periods of arrival; the age then
    (now minus the state's own stamp, both mission time) is the uplink delay plus at most that
    period. With symmetric links it is also the downlink delay the command will meet.
    """

    def __init__(self, window: int = 25) -> None:
        if window < 1:
            raise ValueError(f"window: need >= 1 sample, got {window}")
        self.window = window
        self._last: dict[int, float] = {}
        self._ages: dict[int, deque[float]] = {}

    def observe(self, uid: int, stamp_s: float, now_s: float) -> None:
        """A state of vehicle uid stamped stamp_s, seen at now_s."""
        if self._last.get(uid) == stamp_s:
            return
        self._last[uid] = stamp_s
        self._ages.setdefault(uid, deque(maxlen=self.window)).append(max(0.0, now_s - stamp_s))

    def estimate(self, uid: int) -> float:
        """Median first-sight age (0 before any state)."""
        ages = self._ages.get(uid)
        return float(np.median(ages)) if ages else 0.0

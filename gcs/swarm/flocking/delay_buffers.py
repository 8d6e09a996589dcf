"""Time-delay compensation buffers of section 6.2.5, pure logic shared by GCS and vehicles.

- `StatusBuffer` (6.2.5.1, control center): the newest state per UGV by *vehicle* timestamp;
  late or reordered reports never overwrite a newer one.
- `ControlInputBuffer` / `FleetInputBuffer` (6.2.5.2, on each UGV): the last n_tau predictive
  sequences. In "timed" mode (compensation on) the UGV applies, at vehicle time t, element
  floor((t - t0) / dt) of the newest plan that covers t, falling back to older plans while a
  newer one is late or not yet valid; when nothing covers t it brakes. In "first" mode (the
  uncompensated baseline) it applies element 0 of the newest plan received, whatever its age.
  `FleetInputBuffer` is the same logic vectorized over a fleet (direct engine, GCS prediction).
- `CentreBuffer` (6.2.5.3, on each UAV): the newest UGV-group centre by timestamp, predicted
  forward at its velocity to now (compensation on) or used as received.

The chapter describes these buffers only in prose and figures (6.11-6.14); the rules above are
our reading of them and are what the tests pin down.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from gcs.swarm.flocking.ugv_prediction import clip_norm, step_double_integrator

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]
BufferMode = Literal["timed", "first"]
_EPS = 1e-9


@dataclass(frozen=True)
class UgvStatus:
    """UGV states as received: ids (N,), NE positions and velocities (N, 2), vehicle stamps (N,).

    `active_plan_id` (N,), optional, is the plan each rover was executing at its stamp
    (SWARM_SEQUENCE_STATUS.plan_id; 0 or -1: none); it lets the control center measure the
    downlink delay.
    """

    ids: IntArray
    pos_ne_m: Array
    vel_ne_m_s: Array
    stamp_s: Array
    active_plan_id: IntArray | None = None

    def __post_init__(self) -> None:
        n = len(self.ids)
        if self.active_plan_id is not None and np.shape(self.active_plan_id) != (n,):
            raise ValueError(
                f"UgvStatus.active_plan_id must have shape ({n},), "
                f"got {np.shape(self.active_plan_id)}"
            )
        for name, shape in (("pos_ne_m", (n, 2)), ("vel_ne_m_s", (n, 2)), ("stamp_s", (n,))):
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(
                    f"UgvStatus.{name} must have shape {shape}, got {np.shape(getattr(self, name))}"
                )
        finite = np.isfinite(self.pos_ne_m).all() and np.isfinite(self.vel_ne_m_s).all()
        if not finite or not np.isfinite(self.stamp_s).all():
            raise ValueError("UgvStatus holds a non-finite position, velocity or stamp")
        if len(np.unique(self.ids)) != n:
            raise ValueError(f"UgvStatus.ids has duplicates: {list(self.ids)}")


class StatusBuffer:
    """Newest (stamp, position, velocity) per UGV id (6.2.5.1)."""

    def __init__(self) -> None:
        self._latest: dict[int, tuple[float, Array, Array]] = {}

    def __len__(self) -> int:
        return len(self._latest)

    def update(self, status: UgvStatus) -> int:
        """Keep each report only if newer than what we hold; returns how many were kept."""
        kept = 0
        for k, uid in enumerate(np.asarray(status.ids).tolist()):
            stamp = float(status.stamp_s[k])
            held = self._latest.get(uid)
            if held is None or stamp > held[0]:
                self._latest[uid] = (stamp, status.pos_ne_m[k].copy(), status.vel_ne_m_s[k].copy())
                kept += 1
        return kept

    def forget(self, uid: int) -> None:
        """Drop a UGV (lost or removed)."""
        self._latest.pop(int(uid), None)

    def snapshot(self, ids: IntArray | None = None) -> UgvStatus:
        """The held states for `ids` (default: all, sorted); an unknown id is a KeyError."""
        keys = sorted(self._latest) if ids is None else [int(i) for i in ids]
        missing = [k for k in keys if k not in self._latest]
        if missing:
            raise KeyError(f"no status held for UGV ids {missing}")
        rows = [self._latest[k] for k in keys]
        return UgvStatus(
            ids=np.asarray(keys, dtype=np.int64),
            pos_ne_m=np.array([r[1] for r in rows], dtype=float).reshape(-1, 2),
            vel_ne_m_s=np.array([r[2] for r in rows], dtype=float).reshape(-1, 2),
            stamp_s=np.array([r[0] for r in rows], dtype=float),
        )


class FleetInputBuffer:
    """The UGV control-input buffer (6.2.5.2) for N vehicles at once, n_tau plans each."""

    def __init__(self, n_vehicles: int, n_tau: int, max_length: int, mode: BufferMode = "timed"):
        if n_vehicles < 0 or n_tau < 1 or max_length < 1:
            raise ValueError(
                f"FleetInputBuffer needs n_vehicles >= 0, n_tau >= 1, max_length >= 1; got "
                f"{n_vehicles}, {n_tau}, {max_length}"
            )
        if mode not in ("timed", "first"):
            raise ValueError(f"FleetInputBuffer.mode must be 'timed' or 'first', got {mode!r}")
        self.mode: BufferMode = mode
        self.n_tau = n_tau
        self.max_length = max_length
        self.plan_id = np.full((n_vehicles, n_tau), -1, dtype=np.int64)
        self.t0_s = np.zeros((n_vehicles, n_tau))
        self.dt_s = np.ones((n_vehicles, n_tau))
        self.length = np.zeros((n_vehicles, n_tau), dtype=np.int64)
        self.acc = np.zeros((n_vehicles, n_tau, max_length, 2))
        self.available_s = np.full((n_vehicles, n_tau), -np.inf)

    @property
    def n_vehicles(self) -> int:
        """How many vehicles the buffer serves."""
        return self.plan_id.shape[0]

    def push(
        self,
        row: int,
        plan_id: int,
        t0_s: float,
        dt_s: float,
        acc_ne_m_s2: Array,
        available_s: float = -np.inf,
    ) -> bool:
        """Store one vehicle's sequence; False if it is a duplicate or older than all held.

        `available_s` is when the vehicle has it (a vehicle pushes on arrival and leaves the
        default; the control center's replica sets send time + assumed downlink delay).
        """
        acc = np.asarray(acc_ne_m_s2, dtype=float)
        if acc.ndim != 2 or acc.shape[1] != 2 or not 1 <= len(acc) <= self.max_length:
            raise ValueError(
                f"acc_ne_m_s2 must be (L, 2) with 1 <= L <= {self.max_length}, got {acc.shape}"
            )
        if not (dt_s > 0.0 and np.isfinite(t0_s) and np.isfinite(acc).all()):
            raise ValueError(f"bad sequence: t0_s={t0_s}, dt_s={dt_s} or non-finite acc")
        ids = self.plan_id[row]
        if plan_id < 0 or (ids == plan_id).any():
            return False
        slot = int(np.argmin(ids))  # an empty slot (-1) or the oldest plan
        if ids[slot] >= 0 and ids[slot] > plan_id:
            return False
        self.plan_id[row, slot] = plan_id
        self.t0_s[row, slot] = t0_s
        self.dt_s[row, slot] = dt_s
        self.length[row, slot] = len(acc)
        self.acc[row, slot, : len(acc)] = acc
        self.available_s[row, slot] = available_s
        return True

    def push_rows(
        self,
        rows: IntArray,
        plan_id: int,
        t0_s: float,
        dt_s: float,
        acc_ne_m_s2: Array,
        available_s: float = -np.inf,
    ) -> NDArray[np.bool_]:
        """`push` of one plan to many vehicles at once (acc (R, L, 2), row r gets acc[r]):
        the same rule per row, one pass instead of R calls (the replica at 500 UGVs)."""
        rows = np.asarray(rows, dtype=np.int64)
        acc = np.asarray(acc_ne_m_s2, dtype=float)
        if (
            acc.ndim != 3
            or acc.shape[0] != len(rows)
            or acc.shape[2] != 2
            or not (1 <= acc.shape[1] <= self.max_length)
        ):
            raise ValueError(
                f"acc_ne_m_s2 must be (R={len(rows)}, L, 2) with 1 <= L <= {self.max_length}, "
                f"got {acc.shape}"
            )
        if not (dt_s > 0.0 and np.isfinite(t0_s) and np.isfinite(acc).all()):
            raise ValueError(f"bad sequence: t0_s={t0_s}, dt_s={dt_s} or non-finite acc")
        if plan_id < 0:
            return np.zeros(len(rows), dtype=bool)
        ids = self.plan_id[rows]
        slot = np.argmin(ids, axis=1)
        current = ids[np.arange(len(rows)), slot]
        ok = ~(ids == plan_id).any(axis=1) & ~((current >= 0) & (current > plan_id))
        r, k = rows[ok], slot[ok]
        self.plan_id[r, k] = plan_id
        self.t0_s[r, k] = t0_s
        self.dt_s[r, k] = dt_s
        self.length[r, k] = acc.shape[1]
        self.acc[r, k, : acc.shape[1]] = acc[ok]
        self.available_s[r, k] = available_s
        return ok

    def reestimate_availability(self, delay_s: float) -> None:
        """Every held plan reaches its vehicle delay_s after it was sent (its t0): the control
        center's replica re-dates the plans it sent under an older estimate (before the first
        measurement it assumes the design maximum, and a replica left on that assumption
        predicts rovers braking that are already executing their plans)."""
        held = self.plan_id >= 0
        self.available_s[held] = self.t0_s[held] + delay_s

    def select(self, t_s: Array | float) -> tuple[Array, NDArray[np.bool_], IntArray, IntArray]:
        """Acceleration (N, 2), covered (N,), plan id (N,, -1 if none) and element index at t_s.

        Uncovered vehicles get zero acceleration here; `command` turns that into braking.
        """
        n = self.n_vehicles
        rows = np.arange(n)
        t = np.broadcast_to(np.asarray(t_s, dtype=float), (n,))[:, None]
        held = (self.plan_id >= 0) & (self.available_s <= t)
        if self.mode == "first":
            score = np.where(held, self.plan_id, -1)
            best = np.argmax(score, axis=1)
            covered = score[rows, best] >= 0
            idx = np.zeros(n, dtype=np.int64)
        else:
            k = np.floor((t - self.t0_s) / self.dt_s + _EPS).astype(np.int64)
            valid = held & (k >= 0) & (k < self.length)
            score = np.where(valid, self.plan_id, -1)
            best = np.argmax(score, axis=1)
            covered = score[rows, best] >= 0
            idx = np.where(covered, k[rows, best], 0)
        acc = self.acc[rows, best, idx] * covered[:, None]
        pid = np.where(covered, self.plan_id[rows, best], -1)
        return acc, covered, pid, idx

    def command(
        self, t_s: Array | float, vel_ne_m_s: Array, accel_max_m_s2: float, dt_s: float
    ) -> tuple[Array, NDArray[np.bool_]]:
        """What each vehicle applies now: the buffered element, or braking when uncovered."""
        acc, covered, _, _ = self.select(t_s)
        brake = brake_acceleration(vel_ne_m_s, accel_max_m_s2, dt_s)
        return np.where(covered[:, None], acc, brake), covered


class ControlInputBuffer:
    """One UGV's input buffer (6.2.5.2): the single-vehicle face of `FleetInputBuffer`."""

    def __init__(self, n_tau: int, max_length: int, mode: BufferMode = "timed") -> None:
        self._fleet = FleetInputBuffer(1, n_tau, max_length, mode)

    def push(self, plan_id: int, t0_s: float, dt_s: float, acc_ne_m_s2: Array) -> bool:
        """Store a sequence (element k valid on [t0 + k dt, t0 + (k+1) dt))."""
        return self._fleet.push(0, plan_id, t0_s, dt_s, acc_ne_m_s2)

    def select(self, t_s: float) -> tuple[Array | None, int | None, int | None]:
        """(acceleration (2,), plan id, element index) at t_s, or (None, None, None)."""
        acc, covered, pid, idx = self._fleet.select(t_s)
        if not covered[0]:
            return None, None, None
        return acc[0].copy(), int(pid[0]), int(idx[0])

    def held_plan_ids(self) -> list[int]:
        """Plan ids currently stored, newest first."""
        ids = self._fleet.plan_id[0]
        return sorted((int(i) for i in ids if i >= 0), reverse=True)


class DownlinkDelayEstimator:
    """Control center -> UGV delay (tau_cg) measured from the rovers' own reports.

    A rover executes the newest plan that covers now from the moment it arrives, so the first
    report (by vehicle stamp) in which rover i names plan p bounds p's delay from above within
    one telemetry period: sample = stamp - send time of p. The estimate is a high quantile of
    the recent samples (random delays must be covered); before the first sample it is
    `initial_s` once reports carry plan ids, and `uninformed_s` while none ever has (a link
    that never reports executed plans cannot be measured).
    """

    def __init__(
        self,
        initial_s: float,
        uninformed_s: float = 0.0,
        quantile: float = 0.9,
        window: int = 60,
    ) -> None:
        if not 0.0 <= quantile <= 1.0:
            raise ValueError(f"quantile must be in [0, 1], got {quantile}")
        self.initial_s = initial_s
        self.uninformed_s = uninformed_s
        self.informed = False
        self.quantile = quantile
        self._samples: deque[float] = deque(maxlen=window)
        self._sent_s: dict[int, float] = {}
        self._newest_seen: dict[int, int] = {}

    def sent(self, plan_id: int, t_s: float) -> None:
        """Record when a plan left the control center."""
        self._sent_s[int(plan_id)] = float(t_s)
        if len(self._sent_s) > 256:
            for old in sorted(self._sent_s)[:-128]:
                del self._sent_s[old]

    def observe(self, status: UgvStatus) -> None:
        """Take the executed-plan reports of a status batch."""
        if status.active_plan_id is None:
            return
        self.informed = True
        for uid, pid, stamp in zip(
            np.asarray(status.ids).tolist(),
            np.asarray(status.active_plan_id).tolist(),
            np.asarray(status.stamp_s).tolist(),
            strict=True,
        ):
            if pid <= 0 or pid <= self._newest_seen.get(uid, 0):
                continue
            self._newest_seen[uid] = pid
            sent = self._sent_s.get(pid)
            if sent is not None and stamp >= sent:
                self._samples.append(stamp - sent)

    @property
    def samples(self) -> int:
        """How many delay samples the estimate rests on."""
        return len(self._samples)

    def estimate_s(self) -> float:
        """The delay to plan for."""
        if not self._samples:
            return self.initial_s if self.informed else self.uninformed_s
        return float(np.quantile(np.asarray(self._samples), self.quantile))


def brake_acceleration(vel_ne_m_s: Array, accel_max_m_s2: float, dt_s: float) -> Array:
    """Decelerate to a stop at up to accel_max without overshooting within one step dt_s."""
    return clip_norm(-np.asarray(vel_ne_m_s, dtype=float) / max(dt_s, 1e-9), accel_max_m_s2)


def predict_to(
    status: UgvStatus,
    now_s: float,
    executed: FleetInputBuffer,
    accel_max_m_s2: float,
    speed_max_m_s: float,
    max_step_s: float = 0.1,
) -> tuple[Array, Array]:
    """Each UGV's state carried from its stamp to now_s (6.2.5.1 prediction).

    `executed` is the control center's replica of the UGVs' input buffers (row k = status row
    k) holding the plans sent, so the prediction applies the same elements the rovers apply,
    braking included. Steps run on an absolute grid of `max_step_s` (so plan elements, which
    start on multiples of the control period, are never straddled); each UGV joins the grid
    at its own stamp. Stamps in the future (clock skew) are not rewound.
    """
    if executed.n_vehicles != len(status.ids):
        raise ValueError(
            f"executed buffer serves {executed.n_vehicles} UGVs, status has {len(status.ids)}"
        )
    pos = np.array(status.pos_ne_m, dtype=float)
    vel = np.array(status.vel_ne_m_s, dtype=float)
    stamp = np.asarray(status.stamp_s, dtype=float)
    if len(stamp) == 0 or stamp.min() >= now_s:
        return pos, vel
    first = math.floor(stamp.min() / max_step_s + 1e-9) + 1
    last = math.ceil(now_s / max_step_s - 1e-9)
    inner = [k * max_step_s for k in range(first, last)]
    grid = [float(stamp.min()), *inner, float(now_s)]
    for g0, g1 in itertools.pairwise(grid):
        a = np.maximum(g0, stamp)
        b = np.maximum(g1, stamp)
        h = b - a
        if not np.any(h > 0.0):
            continue
        acc, _ = executed.command(0.5 * (a + b), vel, accel_max_m_s2, max_step_s)
        pos, vel = step_double_integrator(pos, vel, acc, h[:, None], accel_max_m_s2, speed_max_m_s)
    return pos, vel


@dataclass(frozen=True)
class UgvCentre:
    """The UGV group centre the control center broadcasts to UAVs (FOLLOW_TARGET)."""

    pos_ne_m: Array
    vel_ne_m_s: Array
    stamp_s: float

    def predict(self, t_s: float) -> tuple[Array, Array]:
        """Position and velocity extrapolated at constant velocity to t_s."""
        return self.pos_ne_m + self.vel_ne_m_s * (t_s - self.stamp_s), self.vel_ne_m_s


class CentreBuffer:
    """One UAV's centre buffer (6.2.5.3): keeps the newest centre by stamp."""

    def __init__(self) -> None:
        self.latest: UgvCentre | None = None

    def push(self, centre: UgvCentre) -> bool:
        """Keep the centre if it is newer than the one held."""
        if not (np.isfinite(centre.pos_ne_m).all() and np.isfinite(centre.vel_ne_m_s).all()):
            return False
        if self.latest is not None and centre.stamp_s <= self.latest.stamp_s:
            return False
        self.latest = centre
        return True

    def estimate(self, t_s: float, predict: bool) -> tuple[Array, Array] | None:
        """The centre at t_s: predicted forward (compensation) or as received; None if none."""
        if self.latest is None:
            return None
        if predict:
            return self.latest.predict(t_s)
        return self.latest.pos_ne_m, self.latest.vel_ne_m_s

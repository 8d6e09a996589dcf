"""UGV control-input buffer (6.2.5.2), vectorized over rovers.

Each rover holds up to n_tau predictive sequences (SWARM_ACCEL_SEQUENCE). Element k of a plan
applies on [t0 + k dt, t0 + (k + 1) dt) of the vehicle clock. Every physics step the rover uses the
newest plan (highest plan_id) that covers now; when the newest has not arrived or does not
cover now, an older one that still does (the chapter's delay compensation); when none does the
rover brakes to a stop ("starved").

Counting (SWARM_SEQUENCE_STATUS): a step is "delayed" when it executes element k >= 1 of a plan
or a plan older than the newest held; without network delay the chapter's rover only ever
uses the first element (this assumes the plan's dt equals the control period, as in 6.2.4).
A plan numbered below the newest held is taken as a control-center restart (and clears the
buffer) once the newest plan has expired; otherwise it is a late duplicate and dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_ELEMENTS = 8  # SWARM_ACCEL_SEQUENCE carries at most 8 elements


@dataclass(frozen=True, slots=True)
class BufferLookup:
    """What every rover executes now: acceleration, validity, plan and element, flags."""

    acc_ne_m_s2: np.ndarray
    covered: np.ndarray
    plan_id: np.ndarray
    element: np.ndarray
    delayed: np.ndarray
    starved: np.ndarray


class AccelSequenceBuffer:
    """n_tau slots per rover; `insert` is per message, `lookup` is vectorized per step."""

    def __init__(self, n_vehicles: int, n_tau: int) -> None:
        if n_tau < 1:
            raise ValueError(f"n_tau must be >= 1, got {n_tau}")
        self.n_tau = n_tau
        self.plan_id = np.full((n_vehicles, n_tau), -1, dtype=np.int64)
        self.t0_s = np.zeros((n_vehicles, n_tau))
        self.dt_s = np.ones((n_vehicles, n_tau))
        self.count = np.zeros((n_vehicles, n_tau), dtype=np.int64)
        self.acc = np.zeros((n_vehicles, n_tau, MAX_ELEMENTS, 2))
        self.delayed_steps = np.zeros(n_vehicles, dtype=np.int64)
        self.starved_steps = np.zeros(n_vehicles, dtype=np.int64)
        self.dropped = np.zeros(n_vehicles, dtype=np.int64)

    def clear(self, i: int) -> None:
        """Forget every plan of rover i (e.g. another setpoint source took over)."""
        self.plan_id[i] = -1
        self.count[i] = 0

    def buffered(self) -> np.ndarray:
        """Plans held per rover."""
        return np.count_nonzero(self.plan_id >= 0, axis=1)

    def has_plans(self) -> np.ndarray:
        """Rovers with at least one plan held."""
        return np.any(self.plan_id >= 0, axis=1)

    def insert(self, i: int, plan_id: int, t0_s: float, dt_s: float, acc_ne: np.ndarray) -> bool:
        """Store one plan for rover i; False when it was dropped (duplicate or older than all)."""
        acc_ne = np.asarray(acc_ne, dtype=float).reshape(-1, 2)
        k = acc_ne.shape[0]
        if not 1 <= k <= MAX_ELEMENTS or dt_s <= 0.0:
            raise ValueError(f"plan needs 1..{MAX_ELEMENTS} elements and dt > 0, got {k}, {dt_s}")
        ids = self.plan_id[i]
        held = ids >= 0
        if np.any(ids == plan_id):
            self.dropped[i] += 1
            return False
        if np.any(held) and plan_id < ids.max():
            newest = int(np.argmax(ids))
            end = self.t0_s[i, newest] + self.count[i, newest] * self.dt_s[i, newest]
            if t0_s >= end:
                self.clear(i)
                held = ids >= 0
        if np.all(held):
            slot = int(np.argmin(ids))
            if plan_id < ids[slot]:
                self.dropped[i] += 1
                return False
        else:
            slot = int(np.argmin(held))
        self.plan_id[i, slot] = plan_id
        self.t0_s[i, slot] = t0_s
        self.dt_s[i, slot] = dt_s
        self.count[i, slot] = k
        self.acc[i, slot, :] = 0.0
        self.acc[i, slot, :k] = acc_ne
        return True

    def lookup(self, t_s: float, count_steps: np.ndarray | None = None) -> BufferLookup:
        """The element every rover applies at vehicle time t_s.

        `count_steps` (bool per rover) selects the rovers whose delayed/starved counters advance
        (those actually driven by the buffer this step).
        """
        k = np.floor((t_s - self.t0_s) / self.dt_s + 1e-9).astype(np.int64)
        covers = (self.plan_id >= 0) & (k >= 0) & (k < self.count)
        score = np.where(covers, self.plan_id, -1)
        best = np.argmax(score, axis=1)
        rows = np.arange(self.plan_id.shape[0])
        covered = score[rows, best] >= 0
        k_best = np.clip(k[rows, best], 0, MAX_ELEMENTS - 1)
        acc = np.where(covered[:, None], self.acc[rows, best, k_best], 0.0)
        plan = np.where(covered, self.plan_id[rows, best], 0)
        newest = self.plan_id.max(axis=1)
        delayed = covered & ((k_best >= 1) | (plan < newest))
        starved = ~covered & (newest >= 0)
        if count_steps is not None:
            self.delayed_steps += delayed & count_steps
            self.starved_steps += starved & count_steps
        return BufferLookup(acc, covered, plan, np.where(covered, k_best, 0), delayed, starved)

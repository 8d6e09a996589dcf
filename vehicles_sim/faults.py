"""Executes a scenario's fault schedule (gcs.config.faults) on the running fleet.

Called after every physics step with the simulated time; each fault starts and ends once.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

from gcs.config.faults import FaultEvent
from vehicles_sim.fleet.base import HOLD

log = logging.getLogger(__name__)


@dataclass
class _Active:
    fault: FaultEvent
    started: bool = False
    ended: bool = False


class FaultInjector:
    """A runner step hook."""

    def __init__(self, runner: Any, faults: list[FaultEvent]) -> None:
        self.runner = runner
        self.faults = [_Active(f) for f in faults]
        self.log: list[tuple[float, str]] = []

    def __call__(self, t_s: float) -> None:
        for a in self.faults:
            f = a.fault
            if not a.started and t_s >= f.start_s:
                a.started = True
                self._begin(f, t_s)
            elif a.started and not a.ended and t_s >= f.start_s + f.duration_s:
                a.ended = True
                self._end(f, t_s)

    def _target(self, f: FaultEvent) -> tuple[Any, Any]:
        rt = self.runner.kinds[f.vehicle_kind]
        return rt.fleet, rt.endpoints[f.index]

    def _begin(self, f: FaultEvent, t_s: float) -> None:
        fleet, ep = self._target(f)
        ep.radio_off = True
        if f.kind == "vehicle_down":
            fleet.set_mode(f.index, HOLD, by_user=False)
            if f.vehicle_kind == "ugv":
                fleet.arm(f.index, False, force=True)
        self.log.append((t_s, f"{f.kind} {f.vehicle_kind}[{f.index}] begins"))
        log.warning("fault: %s %s[%d] at t=%.1f s", f.kind, f.vehicle_kind, f.index, t_s)

    def _end(self, f: FaultEvent, t_s: float) -> None:
        _, ep = self._target(f)
        ep.radio_off = False
        self.log.append((t_s, f"{f.kind} {f.vehicle_kind}[{f.index}] ends"))
        log.warning("fault over: %s %s[%d] at t=%.1f s", f.kind, f.vehicle_kind, f.index, t_s)

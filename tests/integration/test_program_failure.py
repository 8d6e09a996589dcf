"""A failure inside a mission program still ends with every vehicle holding and the mission in a
terminal state that says why: the real flocking program and real simulated vehicles over UDP,
with the program's planning loop broken after its first control steps."""

from __future__ import annotations

import httpx
import numpy as np

from gcs.config import load_scenario
from gcs.config.scenario import Scenario
from gcs.services.control_center import ControlCenter
from gcs.services.programs.flocking import FlockingProgram
from tests.api.live import AUTH, LiveGcs, wait_until
from vehicles_sim.fleet.base import HOLD, OFFBOARD
from vehicles_sim.runner import SimRunner

# The vehicles' own offboard-loss failsafe is pushed out of reach: the hold must come from the
# control center, not from setpoints timing out on the vehicle.
OVERRIDES = [
    "time_scale=4",
    "sim.offboard_loss_s=60",
    "link.gcs_failsafe_timeout_s=30",
    "link.heartbeat_timeout_s=30",
    "link.signing.enabled=false",
]


class BrokenPlanning(FlockingProgram):
    """The flocking program whose planning loop raises after a few control steps."""

    async def _plan_loop(self) -> None:
        for _ in range(3):
            await self.cc.clock.sleep(self.cfg.period_s)
        raise RuntimeError("planner blew up (injected)")


def broken(scenario: Scenario, cc: ControlCenter, seed: int) -> FlockingProgram:
    return BrokenPlanning(scenario, cc, seed)


def test_a_failing_program_leaves_every_vehicle_holding() -> None:
    scenario = load_scenario("heterogeneous", OVERRIDES)
    with LiveGcs(scenario, program_factory=broken) as gcs:
        runner = SimRunner(scenario, gcs=gcs.udp).start()
        try:
            wait_until(lambda: len(gcs.runtime.cc.store.records) == 16, 20, "the fleet")  # type: ignore[union-attr]
            with httpx.Client(base_url=gcs.base_url, headers=AUTH, timeout=20) as c:
                body = {"scenario": "heterogeneous", "overrides": OVERRIDES}
                mid = c.post("/api/v1/missions", json=body).json()["id"]
                assert c.post(f"/api/v1/missions/{mid}/start").status_code == 200

                def modes() -> np.ndarray:
                    t = runner.truth()
                    return np.concatenate([t["uav"]["mode"], t["ugv"]["mode"]])

                wait_until(lambda: bool(np.all(modes() == OFFBOARD)), 40, "the fleet in OFFBOARD")
                wait_until(
                    lambda: c.get(f"/api/v1/missions/{mid}").json()["state"] == "failed",
                    40,
                    "the mission to fail",
                )
                rec = c.get(f"/api/v1/missions/{mid}").json()
                assert "planner blew up (injected)" in rec["reason"]
                wait_until(lambda: bool(np.all(modes() == HOLD)), 5, "every vehicle holding")
                speeds = np.hypot(*runner.truth()["ugv"]["vel_ned_m_s"][:, :2].T)
                wait_until(
                    lambda: float(np.hypot(*runner.truth()["ugv"]["vel_ned_m_s"][:, :2].T).max())
                    < 0.1,
                    15,
                    f"the rovers stopped (speeds {speeds.round(1)})",
                )
        finally:
            runner.stop()

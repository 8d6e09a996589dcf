"""Running a scenario faster than real time without tripping timeouts that are simulated time.

PX4-style timeouts (offboard loss, the GCS-link failsafe, the control center's liveness) are
simulated seconds: at ten times real time half a second of offboard loss is 50 ms of wall
clock, less than a loaded machine's scheduling jitter, and vehicles would drop to HOLD for
no reason. So when a run is sped up, each of them keeps at least a floor of wall-clock time.
The rule is applied as ordinary `--set` overrides, so it shows in every log and results file.
"""

from __future__ import annotations

from gcs.config.scenario import Scenario

# the least wall-clock time a simulated timeout may shrink to
WALL_FLOOR_S = {
    "sim.offboard_loss_s": 0.4,
    "link.gcs_failsafe_timeout_s": 1.5,
    "link.heartbeat_timeout_s": 1.5,
}
MAX_OFFBOARD_LOSS_S = 60.0


def wall_safe_overrides(scenario: Scenario, time_scale: float) -> list[str]:
    """Overrides raising each timeout to its wall-clock floor at this time scale (none at 1x)."""
    current = {
        "sim.offboard_loss_s": scenario.sim.offboard_loss_s,
        "link.gcs_failsafe_timeout_s": scenario.link.gcs_failsafe_timeout_s,
        "link.heartbeat_timeout_s": scenario.link.heartbeat_timeout_s,
    }
    out = []
    for key, floor_s in WALL_FLOOR_S.items():
        needed = floor_s * time_scale
        if key == "sim.offboard_loss_s":
            needed = min(needed, MAX_OFFBOARD_LOSS_S)
        if current[key] < needed * (1.0 - 1e-9):  # the printed value may round down
            out.append(f"{key}={needed:g}")
    return out

"""Operator commands to vehicles, with the rule that keeps them working during a mission.

A command that takes a vehicle out of OFFBOARD (hold, RTL, land, disarm) would otherwise be
undone within a second by the running mission's setpoint stream and OFFBOARD keeper. So the
mission lets go of the vehicle first (for the rest of the mission), then the command is sent;
when the operator has taken every vehicle the mission flies, the mission ends (aborted, with
the command as the reason) instead of running on with nobody to fly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from gcs.domain.ids import VehicleId
from gcs.services.commander import Commander, CommandResult
from gcs.services.missions import MissionManager

# commands after which a vehicle is no longer the mission's
TAKES_VEHICLE = frozenset({"hold", "rtl", "land", "disarm"})


async def operator_command(
    commander: Commander,
    missions: MissionManager,
    vids: Sequence[VehicleId],
    command: str,
    force: bool = False,
    alt_amsl_m: float | None = None,
) -> list[CommandResult]:
    """Send a named command to vehicles (each retried until its ACK); results per vehicle."""
    if not vids:
        return []
    if command in TAKES_VEHICLE:
        missions.release(vids, command)
    if command == "arm":
        results = await commander.arm(vids, force=force)
    elif command == "disarm":
        results = await commander.disarm(vids, force=force)
    elif command == "takeoff":
        results = await commander.takeoff(vids, math.nan if alt_amsl_m is None else alt_amsl_m)
    elif command == "land":
        results = await commander.land(vids)
    elif command == "hold":
        results = await commander.hold(vids)
    elif command == "rtl":
        results = await commander.rtl(vids)
    else:
        raise ValueError(f"unknown command {command!r}")
    if command in TAKES_VEHICLE:
        await missions.end_if_unmanned(command)
    return results

"""GET /health, /vehicles, /vehicles/{id}; POST /vehicles/{id}/commands, /fleet/commands."""

from __future__ import annotations

from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from typing import Annotated

from fastapi import APIRouter, Depends, Path

from gcs.api.auth import require_token
from gcs.api.context import ApiContext, Ctx, known_vehicle
from gcs.api.responses import BODY, E401, E404
from gcs.api.schemas import (
    VEHICLE_ID_PATTERN,
    CommandRequest,
    CommandResponse,
    FleetCommandRequest,
    Health,
    SafetyOut,
    VehicleList,
    VehicleOut,
)
from gcs.api.serialize import command_result_dict, vehicle_dict
from gcs.domain.ids import VehicleId
from gcs.domain.jsonable import jsonable
from gcs.domain.state import LinkState
from gcs.services.commander import CommandResult
from gcs.services.operator import operator_command

router = APIRouter()

VehiclePath = Annotated[
    str,
    Path(pattern=VEHICLE_ID_PATTERN, description="'LINK-SYSID' (e.g. 0-101) or 'SYSID'"),
]


try:
    _VERSION = version("swarmgcs")
except PackageNotFoundError:  # running from a source tree without metadata
    _VERSION = "0"


@router.get("/health", response_model=Health, tags=["health"])
async def health(ctx: Ctx) -> dict:
    """Is the control center up, and what does it see."""
    rt = ctx.runtime
    snap = rt.cc.store.snapshot()
    active = rt.missions.active()
    return {
        "status": "ok",
        "version": _VERSION,
        "scenario": rt.scenario.name,
        "time_s": rt.cc.clock.now_s(),
        "time_scale": rt.cc.clock.time_scale,
        "vehicles": len(snap),
        "connected": sum(s.link_state == LinkState.CONNECTED for s in snap.values()),
        "links": [f"{h}:{p}" for h, p in rt.cc.addresses],
        "active_mission": None if active is None else active.id,
        "truth_available": rt.truth is not None,
        "viser_port": ctx.viser_port,
    }


@router.get("/safety", response_model=SafetyOut, tags=["vehicles"])
async def safety(ctx: Ctx) -> dict:
    """How close vehicles are and have come, from telemetry: pairs inside a safety radius now
    (UGVs; UAVs lose separation only horizontally AND vertically close) and the record."""
    monitor = ctx.runtime.cc.safety
    return {"alerts": monitor.alerts(), "summary": jsonable(monitor.summary())}


@router.get("/vehicles", response_model=VehicleList, tags=["vehicles"])
async def list_vehicles(ctx: Ctx) -> dict:
    """Every vehicle ever discovered (lost ones included, with link_state 'lost')."""
    now = ctx.runtime.cc.clock.now_s()
    states = sorted(ctx.runtime.cc.store.snapshot().values(), key=lambda s: s.id)
    return {"time_s": now, "vehicles": [vehicle_dict(s, now) for s in states]}


@router.get("/vehicles/{vehicle_id}", response_model=VehicleOut, responses=E404, tags=["vehicles"])
async def get_vehicle(vehicle_id: VehiclePath, ctx: Ctx) -> dict:
    """One vehicle: state, link status, mode, armed, last seen."""
    vid = known_vehicle(ctx, vehicle_id, ["path", "vehicle_id"])
    state = ctx.runtime.cc.store.state(vid)
    assert state is not None
    return vehicle_dict(state, ctx.runtime.cc.clock.now_s())


async def _command(ctx: ApiContext, vids: Sequence[VehicleId], req: CommandRequest) -> list:
    rt = ctx.runtime
    return await operator_command(
        rt.cc.commander, rt.missions, vids, req.command, req.force, req.alt_amsl_m
    )


def _response(results: list[CommandResult]) -> dict:
    ok = sum(r.ok for r in results)
    return {
        "results": [command_result_dict(r) for r in results],
        "accepted": ok,
        "rejected": len(results) - ok,
    }


@router.post(
    "/vehicles/{vehicle_id}/commands",
    response_model=CommandResponse,
    responses={**E401, **E404, **BODY},
    tags=["vehicles"],
    dependencies=[Depends(require_token)],
)
async def vehicle_command(vehicle_id: VehiclePath, req: CommandRequest, ctx: Ctx) -> dict:
    """Send one command to one vehicle; answers with its COMMAND_ACK result."""
    vid = known_vehicle(ctx, vehicle_id, ["path", "vehicle_id"])
    return _response(await _command(ctx, [vid], req))


@router.post(
    "/fleet/commands",
    response_model=CommandResponse,
    responses={**E401, **E404, **BODY},
    tags=["vehicles"],
    dependencies=[Depends(require_token)],
)
async def fleet_command(req: FleetCommandRequest, ctx: Ctx) -> dict:
    """Send one command to many vehicles at once; answers with each one's result."""
    store = ctx.runtime.cc.store
    if req.vehicles is not None:
        vids = [known_vehicle(ctx, t, ["body", "vehicles", i]) for i, t in enumerate(req.vehicles)]
        if req.kind is not None:
            vids = [v for v in vids if store.state(v).kind.value == req.kind]  # type: ignore[union-attr]
    else:
        snap = store.snapshot()
        vids = sorted(
            vid
            for vid, s in snap.items()
            if s.link_state == LinkState.CONNECTED
            and (req.kind is None or s.kind.value == req.kind)
        )
    vids = list(dict.fromkeys(vids))  # '101' and '0-101' are one vehicle: command it once
    return _response(await _command(ctx, vids, req))

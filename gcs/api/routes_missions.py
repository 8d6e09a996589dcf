"""POST/GET /missions, GET /missions/{id}, POST /missions/{id}/{start|pause|resume|abort}."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, HTTPException, status

from gcs.api.auth import require_token
from gcs.api.context import Ctx, get_mission, validation_error
from gcs.api.schemas import (
    ErrorOut,
    MissionAction,
    MissionCreate,
    MissionList,
    MissionOut,
    ScenarioList,
)
from gcs.api.serialize import mission_dict
from gcs.config import Scenario, ScenarioError, scenario_from_dict
from gcs.config.loader import apply_overrides, available_scenarios, load_scenario
from gcs.domain.mission import IllegalTransitionError

router = APIRouter(tags=["missions"])

E401 = {401: {"model": ErrorOut, "description": "missing or wrong bearer token"}}
E404 = {404: {"model": ErrorOut, "description": "unknown mission"}}
E409 = {409: {"model": ErrorOut, "description": "not allowed in the mission's state"}}


def _scenario_error(exc: ScenarioError, base: list[str | int]) -> HTTPException:
    field = [p for p in exc.field.split(".") if p and not p.startswith("<")]
    value = exc.value if isinstance(exc.value, (str, int, float, bool)) else None
    return validation_error([*base, *field], f"{exc.field}: {exc.reason}", value)


def build_scenario(body: MissionCreate) -> Scenario:
    """A shipped scenario by name (never a path: names come from config/scenarios/ only), or
    an inline body validated like a TOML file; overrides apply to either. 422 names the field."""
    if isinstance(body.scenario, str):
        known = available_scenarios()
        if body.scenario not in known:
            raise validation_error(
                ["body", "scenario"],
                f"unknown scenario {body.scenario!r} (known: {', '.join(known) or 'none'})",
                body.scenario,
            )
        try:
            return load_scenario(body.scenario, body.overrides)
        except ScenarioError as exc:  # a shipped file is valid: an override made it invalid
            loc: list[str | int] = ["body", "overrides"] if body.overrides else ["body", "scenario"]
            raise _scenario_error(exc, loc) from None
    try:
        data: dict[str, Any] = apply_overrides(body.scenario, body.overrides)
    except ScenarioError as exc:
        raise _scenario_error(exc, ["body", "overrides"]) from None
    try:
        return scenario_from_dict(data, "request body")
    except ScenarioError as exc:
        raise _scenario_error(exc, ["body", "scenario"]) from None


@router.get("/scenarios", response_model=ScenarioList)
async def list_scenarios() -> dict:
    """The shipped scenarios a mission can be created from (config/scenarios/*.toml)."""
    out = []
    for name in available_scenarios():
        try:
            sc = load_scenario(name)
        except ScenarioError as exc:
            out.append({"name": name, "mission": None, "description": "", "error": str(exc)})
            continue
        out.append(
            {"name": name, "mission": sc.mission, "description": sc.description, "error": None}
        )
    return {"scenarios": out}


@router.post(
    "/missions",
    response_model=MissionOut,
    status_code=status.HTTP_201_CREATED,
    responses=E401,
    dependencies=[Depends(require_token)],
)
async def create_mission(body: MissionCreate, ctx: Ctx) -> dict:
    """Create a mission (state 'created') from a scenario name or an inline scenario."""
    scenario = build_scenario(body)
    mission = ctx.runtime.missions.create(scenario, seed=body.seed)
    return mission_dict(mission)


@router.get("/missions", response_model=MissionList)
async def list_missions(ctx: Ctx) -> dict:
    """All missions in creation order, and which one is active."""
    missions = ctx.runtime.missions
    active = missions.active()
    return {
        "missions": [mission_dict(m) for m in missions.list()],
        "active": None if active is None else active.id,
    }


@router.get("/missions/{mission_id}", response_model=MissionOut, responses=E404)
async def read_mission(mission_id: str, ctx: Ctx) -> dict:
    """One mission's record and transition history."""
    return mission_dict(get_mission(ctx, mission_id))


@router.post(
    "/missions/{mission_id}/{action}",
    response_model=MissionOut,
    responses={**E401, **E404, **E409},
    dependencies=[Depends(require_token)],
)
async def mission_action(mission_id: str, action: MissionAction, ctx: Ctx) -> dict:
    """start | pause | resume | abort; 409 when the mission's state does not allow it."""
    get_mission(ctx, mission_id)
    try:
        mission = await ctx.runtime.missions.act(mission_id, action)
    except IllegalTransitionError as exc:
        raise HTTPException(status.HTTP_409_CONFLICT, detail=str(exc)) from None
    return mission_dict(mission)

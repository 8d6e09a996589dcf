"""POST/GET /missions, GET /missions/{id}, POST /missions/{id}/{start|pause|resume|abort}."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, HTTPException, status

from gcs.api.auth import require_token
from gcs.api.context import ApiContext, Ctx, get_mission, validation_error
from gcs.api.responses import BODY, E401, E404, E409, E413
from gcs.api.schemas import (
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
    responses={**E401, **BODY},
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


async def _act(ctx: ApiContext, mission_id: str, action: str) -> dict:
    get_mission(ctx, mission_id)
    try:
        mission = await ctx.runtime.missions.act(mission_id, action)
    except IllegalTransitionError as exc:
        raise HTTPException(status.HTTP_409_CONFLICT, detail=str(exc)) from None
    return mission_dict(mission)


def _action_route(action: str, doc: str) -> None:
    """POST /missions/{id}/<action>: one route per action (so /missions/{id}/map stays GET)."""

    async def endpoint(mission_id: str, ctx: Ctx) -> dict:
        return await _act(ctx, mission_id, action)

    endpoint.__name__ = f"{action}_mission"
    endpoint.__doc__ = f"{doc} 409 when the mission's state does not allow it."
    router.add_api_route(
        f"/missions/{{mission_id}}/{action}",
        endpoint,
        methods=["POST"],
        response_model=MissionOut,
        responses={**E401, **E404, **E409, **E413},
        dependencies=[Depends(require_token)],
        name=f"{action}_mission",
    )


for _action, _doc in (
    ("start", "Start a created mission (one active mission at a time)."),
    ("pause", "Pause a running mission (UGVs stop, UAVs loiter)."),
    ("resume", "Resume a paused mission."),
    ("abort", "Abort a created, running or paused mission (vehicles left holding)."),
):
    _action_route(_action, _doc)

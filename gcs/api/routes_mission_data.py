"""What a mission shows: map layers (JSON or PNG), tracks, detections, metrics, overlay; truth."""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Query, Response, status

from gcs.api.context import Ctx, get_mission
from gcs.api.png import encode_png
from gcs.api.responses import Responses
from gcs.api.schemas import (
    DetectionsOut,
    ErrorOut,
    LayerName,
    MapLayerOut,
    MetricsOut,
    OverlayOut,
    TracksOut,
    TruthOut,
)
from gcs.api.serialize import program_layers, series_since
from gcs.domain.jsonable import finite, jsonable
from gcs.services.missions import Mission
from gcs.views.colormap import colorize, north_up, value_range

log = logging.getLogger(__name__)
router = APIRouter(tags=["mission data"])

E404: Responses = {
    404: {"model": ErrorOut, "description": "unknown mission, or no such layer yet"}
}
PNG_RESPONSE: Responses = {
    200: {
        "content": {"image/png": {"schema": {"type": "string", "format": "binary"}}},
        "description": "the layer as JSON, or with format=png a viridis PNG, north up",
    }
}


def area_of(mission: Mission) -> dict[str, Any] | None:
    """Area geometry: the scenario's world.area, else the program's overlay()['area']."""
    world = mission.scenario.world
    if world is not None:
        a = world.area
        return {"cells_x": a.cells_x, "cells_y": a.cells_y, "cell_size_m": a.cell_size_m}
    if mission.program is not None:
        try:
            area = (mission.program.overlay() or {}).get("area")
        except Exception:
            log.exception("mission %s: overlay() failed", mission.id)
            return None
        if isinstance(area, dict) and {"cells_x", "cells_y", "cell_size_m"} <= area.keys():
            return {k: area[k] for k in ("cells_x", "cells_y", "cell_size_m")}
    return None


def layer_grid(mission: Mission, layer: str) -> tuple[np.ndarray, float]:
    """(cells_x, cells_y) float grid of a layer and the cell size, else 404."""
    layers = program_layers(mission)
    if layer not in layers:
        available = ", ".join(sorted(layers)) or "none"
        raise HTTPException(
            status.HTTP_404_NOT_FOUND,
            detail=f"mission {mission.id!r} has no map layer {layer!r} (available: {available})",
        )
    grid = np.asarray(layers[layer], dtype=float)
    area = area_of(mission)
    if area is not None and grid.ndim == 1 and grid.size == area["cells_x"] * area["cells_y"]:
        grid = grid.reshape(area["cells_x"], area["cells_y"])
    if grid.ndim != 2 or grid.size == 0:
        raise HTTPException(
            status.HTTP_404_NOT_FOUND,
            detail=f"mission {mission.id!r}: layer {layer!r} is not a 2-D grid "
            f"(shape {list(grid.shape)})",
        )
    cell = float(area["cell_size_m"]) if area is not None else 1.0
    return grid, cell


@router.get(
    "/missions/{mission_id}/map",
    response_model=MapLayerOut,
    responses={**E404, **PNG_RESPONSE},
)
async def mission_map(
    mission_id: str,
    ctx: Ctx,
    layer: LayerName = "probability",
    format: Literal["json", "png"] = "json",
    px_per_cell: int = Query(1, ge=1, le=16, description="PNG only: pixels per cell"),
) -> Any:
    """A map layer: values[i][j] = north cell i, east cell j; or a PNG (north up, east right)."""
    mission = get_mission(ctx, mission_id)
    grid, cell = layer_grid(mission, layer)
    if format == "png":
        return Response(
            encode_png(colorize(north_up(grid)), px_per_cell),
            media_type="image/png",
            headers={"Cache-Control": "no-store"},
        )
    rng = value_range(grid)
    head = {
        "mission_id": mission.id,
        "layer": layer,
        "cells_x": int(grid.shape[0]),
        "cells_y": int(grid.shape[1]),
        "cell_size_m": cell,
        "min": None if rng is None else rng[0],
        "max": None if rng is None else rng[1],
    }
    # the MapLayerOut shape, encoded directly: 6 significant digits, NaN -> null
    body = json.dumps(head)[:-1] + ', "values": ' + grid_json(grid) + "}"
    return Response(body, media_type="application/json", headers={"Cache-Control": "no-store"})


def grid_json(grid: np.ndarray, digits: int = 6) -> str:
    """A 2-D float grid as a JSON array of rows, NaN -> null, rounded to `digits` significant
    digits of the largest magnitude (short numbers; 10k cells in a few ms)."""
    finite = np.isfinite(grid)
    big = float(np.abs(grid[finite]).max()) if finite.any() else 0.0
    decimals = digits - 1 - math.floor(math.log10(big)) if big > 0 else 0
    rows = np.round(np.where(finite, grid, 0.0), max(0, decimals)).tolist()
    for i, j in zip(*np.nonzero(~finite), strict=True):
        rows[i][j] = None
    return json.dumps(rows, allow_nan=False)


def _downsample(points: list, max_points: int) -> list:
    if len(points) <= max_points:
        return points
    step = math.ceil(len(points) / max_points)
    out = points[::step]
    if out[-1] is not points[-1]:
        out.append(points[-1])
    return out


@router.get("/missions/{mission_id}/tracks", response_model=TracksOut, responses=E404)
async def mission_tracks(
    mission_id: str,
    ctx: Ctx,
    since_s: float | None = Query(None, description="only points at or after this time"),
    max_points: int = Query(2000, ge=2, le=100_000, description="per vehicle (decimated)"),
) -> dict:
    """Every vehicle's sampled track during the mission: [t_s, north_m, east_m, down_m]."""
    mission = get_mission(ctx, mission_id)
    rec = mission.record
    start = rec.started_s
    if start is None:
        return {"mission_id": mission.id, "since_s": 0.0, "until_s": None, "tracks": []}
    t0 = start if since_s is None or not math.isfinite(since_s) else max(start, since_s)
    t1 = rec.ended_s
    store = ctx.runtime.cc.store
    tracks = []
    for vid, pts in sorted(ctx.runtime.tracks.since(t0).items()):
        window = [p for p in pts if t1 is None or p[0] <= t1]
        if not window:
            continue
        st = store.state(vid)
        tracks.append(
            {
                "vehicle": str(vid),
                "kind": st.kind.value if st is not None else "other",
                "points": [
                    [round(t, 3), round(n, 2), round(e, 2), round(d, 2)]
                    for t, n, e, d in _downsample(window, max_points)
                ],
            }
        )
    return {"mission_id": mission.id, "since_s": t0, "until_s": t1, "tracks": tracks}


def _valid_detection(d: Any) -> bool:
    if not isinstance(d, dict):
        return False
    pos = d.get("pos_ne_m")
    return (
        isinstance(pos, (list, tuple)) and len(pos) == 2 and all(finite(x) is not None for x in pos)
    )


@router.get("/missions/{mission_id}/detections", response_model=DetectionsOut, responses=E404)
async def mission_detections(mission_id: str, ctx: Ctx) -> dict:
    """What the mission believes it found (empty before start and for non-search missions)."""
    mission = get_mission(ctx, mission_id)
    raw = mission.program.detections() if mission.program is not None else []
    dets = [jsonable(d) for d in raw or []]
    good = [d for d in dets if _valid_detection(d)]
    if len(good) != len(dets):
        log.warning(
            "mission %s: %d detections without a finite pos_ne_m dropped",
            mission.id,
            len(dets) - len(good),
        )
    return {"mission_id": mission.id, "detections": good}


@router.get("/missions/{mission_id}/metrics", response_model=MetricsOut, responses=E404)
async def mission_metrics(
    mission_id: str,
    ctx: Ctx,
    since_s: float | None = Query(None, description="only series points at or after this time"),
) -> dict:
    """Summary numbers and time series so far."""
    mission = get_mission(ctx, mission_id)
    metrics: Mapping[str, Any] = mission.program.metrics() if mission.program is not None else {}
    metrics = metrics if isinstance(metrics, Mapping) else {}
    summary = jsonable(metrics.get("summary") or {})
    return {
        "mission_id": mission.id,
        "summary": summary if isinstance(summary, dict) else {},
        "series": series_since(metrics.get("series") or {}, since_s),
    }


def scenario_threats(mission: Mission) -> list[dict[str, Any]]:
    """The scenario's threat zones (prior information, shown even before start)."""
    world = mission.scenario.world
    if world is None:
        return []
    return [
        {
            "id": z.id,
            "kind": z.kind,
            "polygon_ne_m": [list(p) for p in z.polygon_ne_m],
            "height_m": z.height_m,
        }
        for z in world.threats
    ]


@router.get("/missions/{mission_id}/overlay", response_model=OverlayOut, responses=E404)
async def mission_overlay(mission_id: str, ctx: Ctx) -> dict:
    """Leader, group centre, planned tracks, threat zones, area (every key optional)."""
    mission = get_mission(ctx, mission_id)
    overlay = mission.program.overlay() if mission.program is not None else {}
    out = jsonable(overlay) if isinstance(overlay, dict) else {}
    out.pop("mission_id", None)
    if not isinstance(out.get("threats"), list):
        out["threats"] = scenario_threats(mission)
    if "area" not in out:
        area = area_of(mission)
        if area is not None:
            out["area"] = area
    return {"mission_id": mission.id, **out}


@router.get(
    "/truth",
    response_model=TruthOut,
    responses={404: {"model": ErrorOut, "description": "no truth source (not a simulation)"}},
    tags=["simulation"],
)
async def truth(ctx: Ctx) -> dict:
    """Simulated ground truth (targets); 404 in a real deployment. Never fed to planners."""
    source = ctx.runtime.truth
    if source is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, detail="no truth source: not a simulation")
    targets = [jsonable(t) for t in source() or []]
    good = [t for t in targets if _valid_detection(t)]
    return {"time_s": ctx.runtime.cc.clock.now_s(), "targets": good}

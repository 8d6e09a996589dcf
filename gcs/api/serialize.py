"""Domain objects -> JSON-ready dicts (the shapes of gcs.api.schemas), NaN-safe.

Kept apart from the routes so the REST handlers and the WebSocket stream produce exactly the
same payloads, and so programs' numpy output can never put a NaN (invalid JSON) on the wire.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gcs.domain.heading import heading_deg
from gcs.domain.jsonable import finite
from gcs.domain.mission import TRANSITIONS, MissionState
from gcs.domain.state import VehicleState
from gcs.services.commander import CommandResult
from gcs.services.fleet_store import VehicleRecord
from gcs.services.missions import Mission

log = logging.getLogger(__name__)


def _num(x: float | None, digits: int | None) -> float | None:
    """finite() for values already numeric (the hot path: no conversion, no try)."""
    if x is None or x != x or x in (math.inf, -math.inf):  # x != x: NaN
        return None
    return round(x, digits) if digits is not None else float(x)


def _vec(v: Sequence[float | None] | None, digits: int | None) -> list[float | None] | None:
    return None if v is None else [_num(x, digits) for x in v]


def vehicle_dict(
    s: VehicleState | VehicleRecord, now_s: float, digits: int | None = None
) -> dict[str, Any]:
    """VehicleOut as a dict; `digits` rounds positions/velocities (the stream uses 2).

    Reads attributes only, so a fleet store's mutable VehicleRecord (same field names) works
    too: the stream uses the records and skips freezing a snapshot per tick.
    """
    vel = _vec(s.vel_ned_m_s, None)
    speed = None
    if vel is not None:
        vn, ve, vd = vel
        if vn is not None and ve is not None and vd is not None:
            speed = _num(math.sqrt(vn * vn + ve * ve + vd * vd), digits)
    hd = heading_deg(s)
    hb = _num(s.last_heartbeat_s, digits) or 0.0
    age = _num(now_s - s.last_heartbeat_s, digits) or 0.0
    return {
        "id": str(s.id),
        "link": s.id.link,
        "sysid": s.id.sysid,
        "kind": s.kind.value,
        "mav_type": int(s.mav_type),
        "autopilot": int(s.autopilot),
        "mode": s.mode,
        "armed": bool(s.armed),
        "system_status": int(s.system_status),
        "link_state": s.link_state.value,
        "last_heartbeat_s": hb,
        "last_seen_age_s": age if age > 0.0 else 0.0,
        "pos_ned_m": _vec(s.pos_ned_m, digits),
        "vel_ned_m_s": vel if digits is None or vel is None else _vec(vel, digits),
        "speed_m_s": speed,
        "heading_deg": None if hd is None else _num(hd, digits),
        "lat_deg": _num(s.lat_deg, None),
        "lon_deg": _num(s.lon_deg, None),
        "alt_m": _num(s.alt_m, digits),
        "battery_remaining_pct": s.battery_remaining_pct,
        "voltage_v": _num(s.voltage_v, 3),
        "landed_state": s.landed_state,
        "duplicate": bool(s.duplicate),
        "messages": int(s.messages),
        "lost_count": int(s.lost_count),
    }


def command_result_dict(r: CommandResult) -> dict[str, Any]:
    """CommandResultOut as a dict."""
    return {
        "vehicle": r.vehicle,
        "command": r.command,
        "result": r.result,
        "result_code": r.result_code,
        "ok": r.ok,
        "attempts": r.attempts,
        "latency_s": finite(r.latency_s),
    }


_USER_ACTIONS = ("start", "pause", "resume", "abort")


def allowed_actions(state: MissionState) -> list[str]:
    """Operator actions legal from a state (the buttons the dashboard enables)."""
    return [a for a in _USER_ACTIONS if state in TRANSITIONS[a]]


def program_layers(mission: Mission) -> dict[str, np.ndarray]:
    """The program's layers, or {} before start / if the program fails to give them."""
    if mission.program is None:
        return {}
    try:
        layers = mission.program.layers()
    except Exception:
        log.exception("mission %s: layers() failed", mission.id)
        return {}
    return dict(layers) if layers else {}


def mission_dict(mission: Mission, layers: Sequence[str] | None = None) -> dict[str, Any]:
    """MissionOut as a dict."""
    rec = mission.record
    return {
        "id": rec.id,
        "scenario": rec.scenario,
        "kind": rec.kind,
        "state": rec.state.value,
        "seed": int(mission.seed),
        "created_s": finite(rec.created_s) or 0.0,
        "started_s": finite(rec.started_s),
        "ended_s": finite(rec.ended_s),
        "reason": rec.reason,
        "allowed_actions": allowed_actions(rec.state),
        "layers": sorted(layers) if layers is not None else sorted(program_layers(mission)),
        "history": [
            {
                "t_s": finite(t.t_s) or 0.0,
                "action": t.action,
                "from_state": t.from_state.value,
                "to_state": t.to_state.value,
                "reason": t.reason,
            }
            for t in rec.history
        ],
    }


def series_since(
    series: Mapping[str, Any], since_s: float | None = None
) -> dict[str, list[list[float | None]]]:
    """Metric series as [[t_s, value], ...], points with a finite t >= since_s only."""
    out: dict[str, list[list[float | None]]] = {}
    for name, points in (series or {}).items():
        rows: list[list[float | None]] = []
        for p in points if points is not None else ():
            try:
                t, v = p[0], p[1]
            except (TypeError, IndexError, KeyError):
                continue
            tf = finite(t)
            if tf is None or (since_s is not None and tf < since_s):
                continue
            rows.append([tf, finite(v)])
        out[str(name)] = rows
    return out


def latest_points(series: Mapping[str, Any]) -> dict[str, list[float | None]]:
    """The newest [t_s, value] of each series (what the stream pushes)."""
    out: dict[str, list[float | None]] = {}
    for name, rows in series_since(series).items():
        if rows:
            out[name] = rows[-1]
    return out

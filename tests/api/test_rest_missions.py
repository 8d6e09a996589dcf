"""REST: mission lifecycle (create by name or body, 404, 409, 422 naming the field)."""

from __future__ import annotations

import tomllib

import httpx

from gcs.config.loader import SCENARIO_DIR
from tests.api.live import AUTH, LiveGcs

HOLD = {"scenario": "heterogeneous", "overrides": ["mission=none", "duration_s=3600"]}


def _create(client: httpx.Client, body: dict) -> dict:
    r = client.post("/api/v1/missions", json=body, headers=AUTH)
    assert r.status_code == 201, r.text
    return r.json()


def _act(client: httpx.Client, mid: str, action: str) -> httpx.Response:
    return client.post(f"/api/v1/missions/{mid}/{action}", headers=AUTH)


def test_scenarios_listed(client: httpx.Client) -> None:
    names = {s["name"]: s for s in client.get("/api/v1/scenarios").json()["scenarios"]}
    assert names["heterogeneous"]["mission"] == "flocking"
    assert names["search"]["mission"] == "search"
    assert all(s["error"] is None for s in names.values())


def test_lifecycle_by_name(live: LiveGcs, client: httpx.Client) -> None:
    m = _create(client, HOLD)
    mid = m["id"]
    assert m["state"] == "created" and m["kind"] == "none" and m["scenario"] == "heterogeneous"
    assert m["allowed_actions"] == ["start", "abort"] and m["started_s"] is None
    assert client.get(f"/api/v1/missions/{mid}").json() == m
    assert mid in [x["id"] for x in client.get("/api/v1/missions").json()["missions"]]

    r = _act(client, mid, "start")
    assert r.status_code == 200 and r.json()["state"] == "running"
    assert r.json()["allowed_actions"] == ["pause", "abort"]
    assert client.get("/api/v1/missions").json()["active"] == mid
    assert client.get("/api/v1/health").json()["active_mission"] == mid
    r = _act(client, mid, "start")
    assert r.status_code == 409 and "cannot start a running mission" in r.json()["detail"]
    assert _act(client, mid, "resume").status_code == 409
    assert _act(client, mid, "pause").json()["state"] == "paused"
    assert _act(client, mid, "pause").status_code == 409
    assert _act(client, mid, "resume").json()["state"] == "running"
    done = _act(client, mid, "abort").json()
    assert done["state"] == "aborted" and done["allowed_actions"] == []
    assert [h["action"] for h in done["history"]] == ["start", "pause", "resume", "abort"]
    assert done["ended_s"] >= done["started_s"]
    # illegal transitions from a terminal state: 409, and the record is unchanged
    for action in ("start", "pause", "resume", "abort"):
        assert _act(client, mid, action).status_code == 409
    assert client.get(f"/api/v1/missions/{mid}").json() == done


def test_one_active_mission_at_a_time(live: LiveGcs, client: httpx.Client) -> None:
    a = _create(client, HOLD)["id"]
    b = _create(client, HOLD)["id"]
    assert _act(client, a, "start").status_code == 200
    r = _act(client, b, "start")
    assert r.status_code == 409 and f"mission {a} is already active" in r.json()["detail"]
    assert _act(client, a, "abort").status_code == 200
    assert _act(client, b, "start").status_code == 200
    assert _act(client, b, "abort").status_code == 200


def test_inline_scenario_body(live: LiveGcs, client: httpx.Client) -> None:
    data = tomllib.loads((SCENARIO_DIR / "heterogeneous.toml").read_text())
    data.update(name="inline-hold", mission="none", duration_s=5.0)
    m = _create(client, {"scenario": data, "seed": 7})
    assert m["scenario"] == "inline-hold" and m["seed"] == 7 and m["kind"] == "none"


def test_unknown_ids_are_404(client: httpx.Client) -> None:
    for path in ("", "/map", "/tracks", "/detections", "/metrics", "/overlay"):
        r = client.get(f"/api/v1/missions/nope{path}")
        assert r.status_code == 404 and "nope" in r.json()["detail"], path
    assert _act(client, "nope", "start").status_code == 404


def test_invalid_bodies_name_the_field(client: httpx.Client) -> None:
    def detail(body: object) -> dict:
        r = client.post("/api/v1/missions", json=body, headers=AUTH)
        assert r.status_code == 422, r.text
        return r.json()["detail"][0]

    d = detail({"scenario": "no-such-scenario"})
    assert d["loc"] == ["body", "scenario"] and "known: heterogeneous" in d["msg"]
    # a name is never a path
    for name in ("../../etc/passwd", "/etc/hosts", "heterogeneous.toml", "config/scenarios/search"):
        assert detail({"scenario": name})["loc"] == ["body", "scenario"]
    d = detail({"scenario": "heterogeneous", "overrides": ["ugv.count=-1"]})
    assert d["loc"] == ["body", "overrides", "ugv", "count"] and d["input"] == -1
    d = detail({"scenario": "heterogeneous", "overrides": ["no equals sign"]})
    assert d["loc"][:2] == ["body", "overrides"]
    d = detail({"scenario": {"name": "x", "mission": "search"}})
    assert d["loc"][:2] == ["body", "scenario"] and "needs [search]" in d["msg"]
    d = detail({"scenario": {"name": "x", "ugv": {"count": 3, "colour": "red"}}})
    assert d["loc"] == ["body", "scenario", "ugv", "colour"] and "unknown field" in d["msg"]
    d = detail({"scenario": {"name": "x", "time_scale": "fast"}})
    assert d["loc"] == ["body", "scenario", "time_scale"]
    assert detail({"scenerio": "heterogeneous"})["loc"] in (
        ["body", "scenario"],
        ["body", "scenerio"],
    )
    assert detail({"scenario": "heterogeneous", "seed": -1})["loc"] == ["body", "seed"]
    assert detail({"scenario": 42})["loc"][:2] == ["body", "scenario"]
    r = client.post("/api/v1/missions/m1/launch", headers=AUTH)
    assert r.status_code == 404  # no such action route
    r = client.post("/api/v1/missions/m1/map", headers=AUTH)
    assert r.status_code == 405 and r.headers["allow"] == "GET"

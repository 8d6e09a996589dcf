"""REST: health, vehicles, commands (COMMAND_ACK results over real MAVLink), auth."""

from __future__ import annotations

import httpx
import pytest

from gcs.link.dialect import swarmgcs as mav
from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until


def test_health_and_openapi(live: LiveGcs, client: httpx.Client) -> None:
    h = client.get("/api/v1/health").json()
    assert h["status"] == "ok" and h["scenario"] == "heterogeneous"
    assert h["time_scale"] == 10.0 and h["truth_available"] is False
    assert h["links"] == [f"127.0.0.1:{live.udp_port}"]
    doc = client.get("/openapi.json").json()
    paths = doc["paths"]
    for p in [
        "/api/v1/health",
        "/api/v1/vehicles",
        "/api/v1/vehicles/{vehicle_id}",
        "/api/v1/vehicles/{vehicle_id}/commands",
        "/api/v1/fleet/commands",
        "/api/v1/missions",
        "/api/v1/missions/{mission_id}",
        "/api/v1/missions/{mission_id}/start",
        "/api/v1/missions/{mission_id}/pause",
        "/api/v1/missions/{mission_id}/resume",
        "/api/v1/missions/{mission_id}/abort",
        "/api/v1/missions/{mission_id}/map",
        "/api/v1/missions/{mission_id}/tracks",
        "/api/v1/missions/{mission_id}/detections",
        "/api/v1/missions/{mission_id}/metrics",
    ]:
        assert p in paths, p
    # every POST declares the bearer scheme; no GET needs it
    assert doc["components"]["securitySchemes"]["bearer"]["scheme"] == "bearer"
    for path, ops in paths.items():
        for method, op in ops.items():
            assert ("security" in op) == (method == "post"), (method, path)


def test_vehicle_list_and_one(live: LiveGcs, fleet: PeerFleet, client: httpx.Client) -> None:
    body = client.get("/api/v1/vehicles").json()
    ids = [v["id"] for v in body["vehicles"]]
    assert ids == ["0-1", "0-101", "0-102"]  # sorted by (link, sysid)
    by_id = {v["id"]: v for v in body["vehicles"]}
    assert by_id["0-1"]["kind"] == "uav" and by_id["0-101"]["kind"] == "ugv"
    v = client.get("/api/v1/vehicles/0-101").json()
    assert v["link_state"] == "connected" and v["armed"] is False
    assert v["battery_remaining_pct"] == 87 and v["voltage_v"] == pytest.approx(15.8)
    assert 0.0 <= v["last_seen_age_s"] < 3.5
    # the peer flies a known circle: position and speed as sent
    n, e, _d = v["pos_ned_m"]
    assert ((n - 1000) ** 2 + (e - 1000) ** 2) ** 0.5 == pytest.approx(30.0, abs=1e-3)
    assert v["speed_m_s"] == pytest.approx(5.0, abs=1e-4)
    assert 0.0 <= v["heading_deg"] < 360.0
    assert by_id["0-1"]["pos_ned_m"][2] == pytest.approx(-300.0)
    # a bare sysid means link 0
    assert client.get("/api/v1/vehicles/101").json()["id"] == "0-101"


def test_vehicle_unknown_and_malformed(live: LiveGcs, fleet: PeerFleet, client: httpx.Client):
    r = client.get("/api/v1/vehicles/0-200")
    assert r.status_code == 404 and "0-200" in r.json()["detail"]
    r = client.get("/api/v1/vehicles/abc")
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["path", "vehicle_id"]
    # well-formed but impossible (sysid 0 or > 255): no such vehicle
    for vid in ("0-0", "9-999", "256"):
        r = client.post(f"/api/v1/vehicles/{vid}/commands", json={"command": "arm"}, headers=AUTH)
        assert r.status_code == 404, vid


def test_command_one_vehicle_returns_ack(live: LiveGcs, fleet: PeerFleet, client: httpx.Client):
    r = client.post("/api/v1/vehicles/0-101/commands", json={"command": "arm"}, headers=AUTH)
    assert r.status_code == 200
    body = r.json()
    assert body["accepted"] == 1 and body["rejected"] == 0
    (res,) = body["results"]
    assert res["vehicle"] == "0-101" and res["command"] == "COMPONENT_ARM_DISARM"
    assert res["result"] == "ACCEPTED" and res["result_code"] == 0 and res["ok"]
    assert res["attempts"] == 1 and res["latency_s"] > 0
    # the peer really received the COMMAND_LONG with param1 = 1 (arm)
    peer = next(p for p in fleet.peers if p.sysid == 101)
    arms = [m for m in peer.of_type("COMMAND_LONG") if m.command == 400]
    assert arms and arms[-1].param1 == 1.0


def test_fleet_commands_each_vehicle_answers(live: LiveGcs, fleet: PeerFleet, client: httpx.Client):
    r = client.post("/api/v1/fleet/commands", json={"command": "hold"}, headers=AUTH)
    body = r.json()
    assert r.status_code == 200 and body["accepted"] == 3
    assert sorted(x["vehicle"] for x in body["results"]) == ["0-1", "0-101", "0-102"]
    assert {x["command"] for x in body["results"]} == {"DO_SET_MODE"}
    r = client.post("/api/v1/fleet/commands", json={"command": "rtl", "kind": "uav"}, headers=AUTH)
    assert [x["vehicle"] for x in r.json()["results"]] == ["0-1"]
    r = client.post(
        "/api/v1/fleet/commands",
        json={"command": "land", "vehicles": ["0-102", "0-101"]},
        headers=AUTH,
    )
    assert [x["vehicle"] for x in r.json()["results"]] == ["0-102", "0-101"]
    r = client.post(
        "/api/v1/fleet/commands", json={"command": "land", "vehicles": ["0-77"]}, headers=AUTH
    )
    assert r.status_code == 404
    r = client.post(
        "/api/v1/fleet/commands",
        json={"command": "land", "vehicles": ["0-101", "0-x"]},
        headers=AUTH,
    )
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "vehicles", 1]
    r = client.post(
        "/api/v1/fleet/commands",
        json={"command": "land", "vehicles": ["0-101", "101"]},
        headers=AUTH,
    )
    assert [x["vehicle"] for x in r.json()["results"]] == ["0-101"]  # one vehicle, once


def test_denied_and_unanswered_commands_are_reported() -> None:
    def policy(m: object) -> int | None:
        cmd = m.command  # type: ignore[attr-defined]
        if cmd == mav.MAV_CMD_NAV_TAKEOFF:
            return mav.MAV_RESULT_DENIED
        if cmd == mav.MAV_CMD_NAV_LAND:
            return None  # never answers
        return mav.MAV_RESULT_ACCEPTED

    with (
        LiveGcs("heterogeneous", ["time_scale=10"]) as gcs,
        PeerFleet(gcs, n_ugv=1, n_uav=0, ack_policy=policy),
        httpx.Client(base_url=gcs.base_url, timeout=10.0) as c,
    ):
        wait_until(lambda: gcs.runtime.cc.store.records, 5.0, "peer discovered")  # type: ignore[union-attr]
        r = c.post(
            "/api/v1/vehicles/0-101/commands",
            json={"command": "takeoff", "alt_amsl_m": 600.0},
            headers=AUTH,
        ).json()
        assert r["results"][0]["result"] == "DENIED" and r["rejected"] == 1
        r = c.post("/api/v1/vehicles/0-101/commands", json={"command": "land"}, headers=AUTH)
        res = r.json()["results"][0]
        assert res["result"] == "TIMEOUT" and res["attempts"] == 3 and res["result_code"] is None


def test_bad_command_bodies_name_the_field(live: LiveGcs, fleet: PeerFleet, client: httpx.Client):
    url = "/api/v1/vehicles/0-101/commands"
    r = client.post(url, json={"command": "explode"}, headers=AUTH)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "command"]
    r = client.post(url, json={"command": "arm", "forse": True}, headers=AUTH)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "forse"]
    r = client.post(url, json={"command": "takeoff", "alt_amsl_m": "high"}, headers=AUTH)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "alt_amsl_m"]
    r = client.post(url, content=b"{not json", headers={**AUTH, "Content-Type": "application/json"})
    assert r.status_code == 422
    r = client.post(url, json=[1, 2, 3], headers=AUTH)
    assert r.status_code == 422


def test_unauthenticated_posts_are_refused(
    live: LiveGcs, fleet: PeerFleet, client: httpx.Client
) -> None:
    before = len(live.runtime.cc.commander.history)  # type: ignore[union-attr]
    n_missions = len(client.get("/api/v1/missions").json()["missions"])
    cases = [
        ("/api/v1/vehicles/0-101/commands", {"command": "arm"}),
        ("/api/v1/fleet/commands", {"command": "disarm"}),
        ("/api/v1/missions", {"scenario": "heterogeneous"}),
        ("/api/v1/missions/m1/start", None),
    ]
    bad_headers = [
        {},
        {"Authorization": "Bearer wrong-token-0000000000"},
        {"Authorization": f"Basic {AUTH['Authorization'].split()[1]}"},
        {"Authorization": "Bearer"},
        {"Authorization": AUTH["Authorization"] + "x"},
    ]
    for url, body in cases:
        for headers in bad_headers:
            r = client.post(url, json=body, headers=headers)
            assert r.status_code == 401, (url, headers, r.text)
            assert r.headers["www-authenticate"] == "Bearer"
    # nothing was sent to the fleet and no mission was created
    assert len(live.runtime.cc.commander.history) == before  # type: ignore[union-attr]
    assert len(client.get("/api/v1/missions").json()["missions"]) == n_missions
    # even an invalid, malformed or oversized body gets 401 first (no information, no parsing)
    assert client.post("/api/v1/fleet/commands", json={"x": 1}).status_code == 401
    assert client.post("/api/v1/fleet/commands", content=b"\x00{").status_code == 401
    assert client.post("/api/v1/missions", content=b"x" * (3 << 20)).status_code == 401
    assert client.post("/api/v1/no/such/route").status_code == 401

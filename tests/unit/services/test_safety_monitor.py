"""The live closest-approach monitor on the control center's own fleet store: a pair entering the
safety radius is an alert and a fleet event, a UAV pair stacked in altitude is not, and the
record restarts with a mission."""

from __future__ import annotations

from gcs.clock import SimClock
from gcs.config import load_scenario
from gcs.domain.ids import VehicleId
from gcs.domain.state import VehicleKind
from gcs.services.fleet_store import FleetStore
from gcs.services.safety_monitor import LiveSafetyMonitor


def _place(store: FleetStore, sysid: int, kind: VehicleKind, pos: tuple, vel=(0.0, 0.0, 0.0)):
    rec = store.add(VehicleId(0, sysid))
    rec.kind = kind
    rec.pos_ned_m = pos
    rec.vel_ned_m_s = vel
    rec.pos_received_s = 0.0
    return rec


def test_pairs_inside_the_radius_alert_once_and_clear() -> None:
    sc = load_scenario("heterogeneous")  # d = 15 m: UGV safety radius 7.5 m
    store = FleetStore()
    mon = LiveSafetyMonitor(store, SimClock(1.0), sc)
    a = _place(store, 101, VehicleKind.UGV, (0.0, 0.0, 0.0))
    _place(store, 102, VehicleKind.UGV, (20.0, 0.0, 0.0), vel=(-5.0, 0.0, 0.0))
    # UAVs 40 m apart horizontally but 150 m apart vertically: separated
    _place(store, 1, VehicleKind.UAV, (0.0, 0.0, -1000.0))
    _place(store, 2, VehicleKind.UAV, (40.0, 0.0, -1150.0))
    mon.sample(0.0)
    assert mon.alerts() == []
    mon.sample(0.5)  # 102 carried along its velocity for 0.5 s: 17.5 m, still clear
    assert mon.alerts() == []
    store.records[VehicleId(0, 102)].pos_ned_m = (5.0, 0.0, 0.0)
    store.records[VehicleId(0, 102)].pos_received_s = 1.0
    mon.sample(1.0)
    alerts = mon.alerts()
    assert [(x["kind"], x["vehicles"]) for x in alerts] == [("ugv_radius", ["0-101", "0-102"])]
    assert alerts[0]["distance_m"] == 5.0
    events = [e for e in store.events if e.kind == "safety"]
    assert len(events) == 1 and "0-101 and 0-102, 5.0 m" in events[0].detail
    mon.sample(1.2)  # still inside: no second event
    assert len([e for e in store.events if e.kind == "safety"]) == 1
    a.pos_ned_m = (-30.0, 0.0, 0.0)
    a.pos_received_s = 2.0
    store.records[VehicleId(0, 102)].vel_ned_m_s = (0.0, 0.0, 0.0)
    mon.sample(2.0)
    assert mon.alerts() == []
    s = mon.summary()
    assert s["telemetry_safety_ugv_violations"] == 1
    assert s["telemetry_safety_ugv_min_distance_m"] <= 5.0 + 1e-9
    assert s["telemetry_safety_uav_losses"] == 0
    assert s["telemetry_safety_uav_min_horizontal_m"] is None  # never vertically close
    mon.reset()
    assert mon.summary()["telemetry_safety_samples"] == 0

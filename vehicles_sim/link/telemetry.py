"""Telemetry streams: per-message builders over fleet arrays and a vectorized rate scheduler.

Every stream is due per vehicle on its own interval (SET_MESSAGE_INTERVAL changes one vehicle's
entry). All streams of a vehicle share one phase offset, so messages due together leave in one
UDP datagram; offsets are spread across vehicles so the load is even over physics steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.base import MISSION, Capability, FleetBase
from vehicles_sim.link.context import KindLinkState
from vehicles_sim.link.framing import VectorPacker

SENSORS = (
    mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mavlink.MAV_SYS_STATUS_SENSOR_GPS
    | mavlink.MAV_SYS_STATUS_PREARM_CHECK
)
CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
)
FLIGHT_SW_VERSION = (1 << 24) | (14 << 16) | (0 << 8) | 255  # "PX4 1.14.0 official"-shaped
VENDOR_ID, PRODUCT_ID = 0x5357, 0x4753


@dataclass
class KindContext:
    """What builders need besides the fleet: identity and per-vehicle counters."""

    fleet: FleetBase
    origin: GeoOrigin
    mav_type: int
    sysid: np.ndarray
    uid: np.ndarray
    rx_bad: np.ndarray


Builder = Callable[[KindContext, np.ndarray, float], dict[str, Any]]


def _ms(t_s: float) -> int:
    return int(t_s * 1000.0) & 0xFFFFFFFF


def _cm_s(v: np.ndarray) -> np.ndarray:
    return np.clip(np.round(v * 100.0), -32767, 32767)


def heartbeat(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    armed = f.armed[idx]
    base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | np.where(
        armed, mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 0
    )
    status = np.where(armed, mavlink.MAV_STATE_ACTIVE, mavlink.MAV_STATE_STANDBY)
    status = np.where(f.in_failsafe[idx], mavlink.MAV_STATE_CRITICAL, status)
    return {
        "custom_mode": f.mode[idx],
        "type": ctx.mav_type,
        "autopilot": mavlink.MAV_AUTOPILOT_PX4,
        "base_mode": base,
        "system_status": status,
        "mavlink_version": 3,
    }


def global_position_int(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    pos = f.position_ned_m()[idx]
    vel = f.velocity_ned_m_s()[idx]
    geo = ctx.origin.ned_to_geodetic_e7(pos)
    yaw = f.attitude()[2][idx]
    return {
        "time_boot_ms": _ms(t_s),
        "lat": geo[:, 0],
        "lon": geo[:, 1],
        "alt": geo[:, 2],
        "relative_alt": np.round(-pos[:, 2] * 1000.0),
        "vx": _cm_s(vel[:, 0]),
        "vy": _cm_s(vel[:, 1]),
        "vz": _cm_s(vel[:, 2]),
        "hdg": np.round(np.degrees(yaw) * 100.0) % 36000,
    }


def local_position_ned(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    pos = f.position_ned_m()[idx]
    vel = f.velocity_ned_m_s()[idx]
    return {
        "time_boot_ms": _ms(t_s),
        "x": pos[:, 0],
        "y": pos[:, 1],
        "z": pos[:, 2],
        "vx": vel[:, 0],
        "vy": vel[:, 1],
        "vz": vel[:, 2],
    }


def attitude(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    roll, pitch, yaw = (a[idx] for a in f.attitude())
    rr, pr, yr = f.body_rates_rad_s(idx)
    return {
        "time_boot_ms": _ms(t_s),
        "roll": roll,
        "pitch": pitch,
        "yaw": yaw,
        "rollspeed": rr,
        "pitchspeed": pr,
        "yawspeed": yr,
    }


def sys_status(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    remaining = f.battery_remaining()[idx]
    return {
        "onboard_control_sensors_present": SENSORS,
        "onboard_control_sensors_enabled": SENSORS,
        "onboard_control_sensors_health": SENSORS,
        "load": 200,
        "voltage_battery": np.round(4 * (3500.0 + 7.0 * remaining)),
        "current_battery": np.where(f.armed[idx], 1500, 100),
        "battery_remaining": np.round(remaining),
        "errors_comm": np.minimum(ctx.rx_bad[idx], 65535),
    }


def extended_sys_state(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    return {"vtol_state": 0, "landed_state": ctx.fleet.landed_state()[idx]}


def gps_raw_int(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    pos = f.position_ned_m()[idx]
    vel = f.velocity_ned_m_s()[idx]
    geo = ctx.origin.ned_to_geodetic_e7(pos)
    ground = np.hypot(vel[:, 0], vel[:, 1])
    cog = np.degrees(np.arctan2(vel[:, 1], vel[:, 0])) % 360.0
    return {
        "time_usec": int(t_s * 1e6),
        "fix_type": mavlink.GPS_FIX_TYPE_3D_FIX,
        "lat": geo[:, 0],
        "lon": geo[:, 1],
        "alt": geo[:, 2],
        "eph": 80,
        "epv": 120,
        "vel": np.minimum(np.round(ground * 100.0), 65534),
        "cog": np.round(cog * 100.0) % 36000,
        "satellites_visible": 14,
    }


def home_position(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    home = ctx.fleet.home_ned_m[idx]
    geo = ctx.origin.ned_to_geodetic_e7(home)
    return {
        "latitude": geo[:, 0],
        "longitude": geo[:, 1],
        "altitude": geo[:, 2],
        "x": home[:, 0],
        "y": home[:, 1],
        "z": home[:, 2],
        "q": np.array([1.0, 0.0, 0.0, 0.0]),
        "time_usec": int(t_s * 1e6),
    }


def mission_current(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    total = np.array([len(f.missions[i]) for i in idx.tolist()])
    state = np.array([f.mission_state(i) for i in idx.tolist()])
    return {
        "seq": np.minimum(f.mission_seq[idx], np.maximum(total - 1, 0)),
        "total": total,
        "mission_state": state,
        "mission_mode": (f.mode[idx] == MISSION).astype(np.int64),
    }


def vfr_hud(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    f = ctx.fleet
    vel = f.velocity_ned_m_s()[idx]
    pos = f.position_ned_m()[idx]
    return {
        "airspeed": f.airspeed_m_s(idx),
        "groundspeed": np.hypot(vel[:, 0], vel[:, 1]),
        "heading": np.round(np.degrees(f.attitude()[2][idx])) % 360,
        "throttle": f.throttle_pct(idx),
        "alt": ctx.origin.alt_m - pos[:, 2],
        "climb": -vel[:, 2],
    }


def sequence_status(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    return {"time_usec": int(t_s * 1e6), **ctx.fleet.sequence_report(idx)}


def autopilot_version(ctx: KindContext, idx: np.ndarray, t_s: float) -> dict[str, Any]:
    return {
        "capabilities": CAPABILITIES,
        "flight_sw_version": FLIGHT_SW_VERSION,
        "middleware_sw_version": FLIGHT_SW_VERSION,
        "vendor_id": VENDOR_ID,
        "product_id": PRODUCT_ID,
        "uid": ctx.uid[idx],
    }


@dataclass(frozen=True, slots=True)
class StreamDef:
    """A message the vehicle can stream or send on request."""

    msg_cls: type[mavlink.MAVLink_message]
    build: Builder
    default_hz: float  # 0: only on request / SET_MESSAGE_INTERVAL


def stream_defs(
    capabilities: frozenset[Capability], telemetry_hz: float, heartbeat_hz: float
) -> dict[int, StreamDef]:
    """Message id -> definition for one vehicle kind (rates from the scenario's [sim])."""
    m = mavlink
    defs = {
        m.MAVLINK_MSG_ID_HEARTBEAT: StreamDef(m.MAVLink_heartbeat_message, heartbeat, heartbeat_hz),
        m.MAVLINK_MSG_ID_SYS_STATUS: StreamDef(m.MAVLink_sys_status_message, sys_status, 1.0),
        m.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: StreamDef(
            m.MAVLink_extended_sys_state_message, extended_sys_state, 1.0
        ),
        m.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: StreamDef(
            m.MAVLink_global_position_int_message, global_position_int, telemetry_hz
        ),
        m.MAVLINK_MSG_ID_LOCAL_POSITION_NED: StreamDef(
            m.MAVLink_local_position_ned_message, local_position_ned, telemetry_hz
        ),
        m.MAVLINK_MSG_ID_ATTITUDE: StreamDef(m.MAVLink_attitude_message, attitude, telemetry_hz),
        m.MAVLINK_MSG_ID_GPS_RAW_INT: StreamDef(m.MAVLink_gps_raw_int_message, gps_raw_int, 1.0),
        m.MAVLINK_MSG_ID_HOME_POSITION: StreamDef(
            m.MAVLink_home_position_message, home_position, 0.5
        ),
        m.MAVLINK_MSG_ID_MISSION_CURRENT: StreamDef(
            m.MAVLink_mission_current_message, mission_current, 1.0
        ),
        m.MAVLINK_MSG_ID_VFR_HUD: StreamDef(m.MAVLink_vfr_hud_message, vfr_hud, 0.0),
        m.MAVLINK_MSG_ID_AUTOPILOT_VERSION: StreamDef(
            m.MAVLink_autopilot_version_message, autopilot_version, 0.0
        ),
    }
    if Capability.ACCEL_SEQUENCE in capabilities:
        defs[m.MAVLINK_MSG_ID_SWARM_SEQUENCE_STATUS] = StreamDef(
            m.MAVLink_swarm_sequence_status_message, sequence_status, telemetry_hz
        )
    return defs


_EMPTY = np.zeros(0, dtype=np.int64)


class Stream:
    """One message's schedule across the N vehicles of a kind."""

    def __init__(self, msgid: int, sdef: StreamDef, phase_s: np.ndarray, min_interval_s: float):
        self.msgid = msgid
        self.sdef = sdef
        self.packer = VectorPacker(sdef.msg_cls)
        n = phase_s.shape[0]
        self.min_interval_s = min_interval_s
        self.default_interval_s = 1.0 / sdef.default_hz if sdef.default_hz > 0 else math.inf
        self.interval_s = np.full(n, self.default_interval_s)
        self.next_due_s = phase_s + np.where(np.isfinite(self.interval_s), 0.0, np.inf)
        self.earliest_s = float(self.next_due_s.min()) if n else math.inf

    def set_interval(self, i: int, interval_us: float, t_s: float) -> None:
        """SET_MESSAGE_INTERVAL semantics: -1 off, 0 default, else microseconds."""
        if interval_us < 0:
            self.interval_s[i] = math.inf
            self.next_due_s[i] = math.inf
        else:
            value = self.default_interval_s if interval_us == 0 else interval_us * 1e-6
            self.interval_s[i] = max(value, self.min_interval_s)
            self.next_due_s[i] = t_s if math.isfinite(self.interval_s[i]) else math.inf
        self.earliest_s = float(self.next_due_s.min())

    def due(self, t_s: float) -> np.ndarray:
        """Indices due at t_s; advances their deadlines (skipping, never bunching, if late)."""
        if t_s + 1e-9 < self.earliest_s:
            return _EMPTY
        idx = np.flatnonzero(self.next_due_s <= t_s + 1e-9)
        nxt = self.next_due_s[idx] + self.interval_s[idx]
        late = nxt <= t_s
        nxt[late] = t_s + self.interval_s[idx][late]
        self.next_due_s[idx] = nxt
        self.earliest_s = float(self.next_due_s.min())
        return idx


def build_streams(
    defs: dict[int, StreamDef], n: int, dt_s: float, fastest_hz: float, rng: np.random.Generator
) -> dict[int, Stream]:
    """Schedules for N vehicles: one phase per vehicle shared by all its streams."""
    # Spread vehicles over as many physics steps of the fastest period as there are
    # groups of ~64: few vehicles share one packing pass, many are load-balanced.
    steps_per_period = max(1, round(1.0 / (fastest_hz * dt_s)))
    buckets = max(1, min(steps_per_period, math.ceil(n / 64)))
    phase = (rng.permutation(n) % buckets) * dt_s
    return {msgid: Stream(msgid, sdef, phase, dt_s) for msgid, sdef in defs.items()}


class KindTelemetry:
    """A kind's streams over its link counters: the per-step vectorized pass, and one-offs."""

    def __init__(self, ctx: KindContext, streams: dict[int, Stream], link: KindLinkState):
        self.ctx = ctx
        self.streams = streams
        self.link = link

    def pack_one(self, i: int, msgid: int) -> bytes:
        """One message of stream `msgid` for vehicle i now (REQUEST_MESSAGE, events)."""
        stream = self.streams[msgid]
        link = self.link
        idx = np.array([i])
        cols = stream.sdef.build(self.ctx, idx, self.ctx.fleet.t_s)
        seq = np.array([link.next_seq(i)])
        frame = stream.packer.pack(cols, seq, link.sysid[idx], 1, link.signed)[0]
        return link.sign(i, frame) if link.signed else frame

    def due_frames(self, t_s: float) -> tuple[dict[int, list[bytes]], int]:
        """Every frame due at t_s grouped by vehicle row (one datagram each), and their count."""
        buckets: dict[int, list[bytes]] = {}
        link = self.link
        signed = link.signed
        count = 0
        for stream in self.streams.values():
            idx = stream.due(t_s)
            if idx.size == 0:
                continue
            cols = stream.sdef.build(self.ctx, idx, t_s)
            frames = stream.packer.pack(cols, link.take_seqs(idx), link.sysid[idx], 1, signed)
            rows = idx.tolist()
            if signed:
                frames = link.sign_rows(rows, frames)
            for i, f in zip(rows, frames, strict=True):
                bucket = buckets.get(i)
                if bucket is None:
                    buckets[i] = [f]
                else:
                    bucket.append(f)
            count += len(rows)
        return buckets, count

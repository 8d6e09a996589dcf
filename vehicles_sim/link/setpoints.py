"""Offboard inputs for one vehicle: SET_POSITION_TARGET_*, SWARM_ACCEL_SEQUENCE, FOLLOW_TARGET.

Each is converted to local NED and checked (frame, type_mask, NaN, range) before the fleet sees
it. A rejected setpoint is counted and explained in a STATUSTEXT but never acknowledged:
setpoints stream at several Hz and MAVLink defines no ACK for them. A message the vehicle kind
cannot use at all (a sequence sent to a UAV, a follow target sent to a rover) counts as
unhandled, like any other message type the vehicle does not implement.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gcs.domain.frames import GeoOrigin
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.fleet.base import SP_ACC, SP_POS, SP_VEL, Capability, FleetBase
from vehicles_sim.link.context import Address, EndpointCounters, Outbox, finite

LIMIT_POS_M, LIMIT_VEL_M_S, LIMIT_ACC_M_S2 = 1e7, 1000.0, 1000.0
MAX_SEQUENCE = 8  # SWARM_ACCEL_SEQUENCE carries at most 8 accelerations
LOCAL_FRAMES = {
    mavlink.MAV_FRAME_LOCAL_NED: (False, False),  # (offset from vehicle, rotate by yaw)
    mavlink.MAV_FRAME_LOCAL_OFFSET_NED: (True, False),
    mavlink.MAV_FRAME_BODY_NED: (True, True),
    mavlink.MAV_FRAME_BODY_OFFSET_NED: (True, True),
    mavlink.MAV_FRAME_BODY_FRD: (True, True),
}
GLOBAL_SP_FRAMES = {
    mavlink.MAV_FRAME_GLOBAL: False,  # True: altitude relative to home
    mavlink.MAV_FRAME_GLOBAL_INT: False,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT: True,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: True,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT: True,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: True,
}
# POSITION_TARGET_TYPEMASK bits: x|y, z, vx|vy, vz, afx|afy ignored
IGNORE_XY, IGNORE_Z, IGNORE_VXY, IGNORE_VZ, IGNORE_AXY = 0x3, 0x4, 0x18, 0x20, 0xC0


class SetpointHandlers:
    """Setpoint messages for vehicle row `i` of `fleet`."""

    def __init__(
        self,
        fleet: FleetBase,
        i: int,
        origin: GeoOrigin,
        out: Outbox,
        counters: EndpointCounters,
    ) -> None:
        self.fleet = fleet
        self.i = i
        self.origin = origin
        self.out = out
        self.counters = counters
        # fixed per kind: asked once, not per message
        self.takes_sequences = not fleet.unsupported(Capability.ACCEL_SEQUENCE)
        self.takes_follow = not fleet.unsupported(Capability.FOLLOW_TARGET)

    def _reject(self, reason: str, addr: Address) -> None:
        self.counters.setpoints_rejected += 1
        self.out.text(f"setpoint ignored: {reason}", mavlink.MAV_SEVERITY_WARNING, addr)

    def _apply(
        self, mask: int, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray, addr: Address
    ) -> None:
        pos_used = (mask & IGNORE_XY) != IGNORE_XY
        vel_used = (mask & IGNORE_VXY) != IGNORE_VXY
        acc_used = (mask & IGNORE_AXY) != IGNORE_AXY
        used = [pos] if pos_used else []
        used += [vel] if vel_used else []
        used += [acc] if acc_used else []
        if not used:
            self._reject("type_mask uses no position, velocity or acceleration", addr)
            return
        if not all(np.all(np.isfinite(v)) for v in used):
            self._reject("NaN or infinite value", addr)
            return
        if (
            (pos_used and np.abs(pos).max() > LIMIT_POS_M)
            or (vel_used and np.abs(vel).max() > LIMIT_VEL_M_S)
            or (acc_used and np.abs(acc).max() > LIMIT_ACC_M_S2)
        ):
            self._reject("value out of range", addr)
            return
        kind = SP_POS if pos_used else SP_VEL if vel_used else SP_ACC
        self.fleet.setpoint(self.i, kind, pos, vel if vel_used else np.zeros(3), acc)

    def on_local(self, msg: Any, addr: Address) -> None:
        """SET_POSITION_TARGET_LOCAL_NED in a local or body frame."""
        frame = msg.coordinate_frame
        if frame not in LOCAL_FRAMES:
            self._reject(f"frame {frame} unsupported", addr)
            return
        offset, rotate = LOCAL_FRAMES[frame]
        mask = int(msg.type_mask)
        here = self.fleet.position_ned_m()[self.i]
        pos = np.array([msg.x, msg.y, msg.z], dtype=float)
        vel = np.array([msg.vx, msg.vy, msg.vz], dtype=float)
        acc = np.array([msg.afx, msg.afy, msg.afz], dtype=float)
        if mask & IGNORE_Z:
            pos[2] = 0.0 if offset else here[2]
        if mask & IGNORE_VZ:
            vel[2] = 0.0
        if rotate:
            yaw = float(self.fleet.attitude()[2][self.i])
            c, s = math.cos(yaw), math.sin(yaw)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            pos, vel, acc = rot @ pos, rot @ vel, rot @ acc
        if offset:
            pos = here + pos
        self._apply(mask, pos, vel, acc, addr)

    def on_global(self, msg: Any, addr: Address) -> None:
        """SET_POSITION_TARGET_GLOBAL_INT: degE7 latitude/longitude, altitude by frame."""
        frame = msg.coordinate_frame
        if frame not in GLOBAL_SP_FRAMES:
            self._reject(f"frame {frame} unsupported", addr)
            return
        mask = int(msg.type_mask)
        origin = self.origin
        pos = np.full(3, np.nan)
        if (mask & IGNORE_XY) != IGNORE_XY:
            if abs(msg.lat_int) > 900_000_000 or abs(msg.lon_int) > 1_800_000_000:
                self._reject("latitude/longitude out of range", addr)
                return
            alt_amsl = msg.alt + origin.alt_m if GLOBAL_SP_FRAMES[frame] else msg.alt
            if mask & IGNORE_Z:
                alt_amsl = origin.alt_m - float(self.fleet.position_ned_m()[self.i, 2])
            pos = np.array(origin.geodetic_to_ned(msg.lat_int * 1e-7, msg.lon_int * 1e-7, alt_amsl))
        vel = np.array([msg.vx, msg.vy, 0.0 if mask & IGNORE_VZ else msg.vz], dtype=float)
        acc = np.array([msg.afx, msg.afy, msg.afz], dtype=float)
        self._apply(mask, pos, vel, acc, addr)

    def on_accel_sequence(self, msg: Any, addr: Address) -> None:
        """SWARM_ACCEL_SEQUENCE: up to 8 north/east accelerations dt_ms apart from time_usec."""
        if not self.takes_sequences:
            self.counters.rx_unhandled += 1
            return
        count = int(msg.count)
        if not 1 <= count <= MAX_SEQUENCE or msg.dt_ms <= 0:
            self._reject(f"sequence count {count} / dt_ms {msg.dt_ms} invalid", addr)
            return
        acc = np.column_stack([msg.acc_n[:count], msg.acc_e[:count]])
        if not np.all(np.isfinite(acc)) or np.abs(acc).max() > LIMIT_ACC_M_S2:
            self._reject("sequence acceleration NaN or out of range", addr)
            return
        self.fleet.insert_sequence(
            self.i, int(msg.plan_id), msg.time_usec * 1e-6, msg.dt_ms * 1e-3, acc
        )

    def on_follow_target(self, msg: Any, addr: Address) -> None:
        """FOLLOW_TARGET: the UGV group centre (degE7, AMSL; velocity if est_capabilities & 2)."""
        if not self.takes_follow:
            self.counters.rx_unhandled += 1
            return
        vel = np.array(msg.vel[:3], dtype=float) if msg.est_capabilities & 2 else np.zeros(3)
        if (
            abs(msg.lat) > 900_000_000
            or abs(msg.lon) > 1_800_000_000
            or not finite(msg.alt)
            or not np.all(np.isfinite(vel))
            or np.abs(vel).max() > LIMIT_VEL_M_S
        ):
            self._reject("FOLLOW_TARGET out of range", addr)
            return
        pos = np.array(self.origin.geodetic_to_ned(msg.lat * 1e-7, msg.lon * 1e-7, msg.alt))
        self.fleet.offer_centre(self.i, msg.timestamp * 1e-3, pos, vel)

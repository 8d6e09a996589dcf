"""The parameter protocol's table: each vehicle's real tunables, bound to the fleet arrays.

Setting a parameter writes the array entry the next physics step reads, so PARAM_SET is
effective immediately. All values travel as MAV_PARAM_TYPE_REAL32 (no bytewise int encoding).
Names follow PX4 where PX4 has the concept (FW_*, NAV_*, COM_*, MIS_*, RTL_*, GND_*); the
model's own constants use VV_* (velocity-vector loop) and SIM_* (airframe).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

Getter = Callable[[Any, int], float]
Setter = Callable[[Any, int, float], None]


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One parameter: name (<= 16 chars), allowed range, accessors into a fleet."""

    name: str
    lo: float
    hi: float
    get: Getter
    set: Setter | None = None


def _fleet_attr(attr: str, scale: float = 1.0) -> tuple[Getter, Setter]:
    def get(f: Any, i: int) -> float:
        return float(getattr(f, attr)[i]) / scale

    def put(f: Any, i: int, v: float) -> None:
        getattr(f, attr)[i] = v * scale

    return get, put


def _param_attr(attr: str, scale: float = 1.0) -> tuple[Getter, Setter]:
    def get(f: Any, i: int) -> float:
        return float(getattr(f.params, attr)[i]) / scale

    def put(f: Any, i: int, v: float) -> None:
        getattr(f.params, attr)[i] = v * scale

    return get, put


def _spec(name: str, lo: float, hi: float, acc: tuple[Getter, Setter]) -> ParamSpec:
    return ParamSpec(name, lo, hi, acc[0], acc[1])


def _turn_radius() -> tuple[Getter, Setter]:
    def get(f: Any, i: int) -> float:
        r = f.params.turn_radius_min_m[i]
        return 0.0 if math.isnan(r) else float(r)

    def put(f: Any, i: int, v: float) -> None:
        f.params.turn_radius_min_m[i] = np.nan if v <= 0.0 else v

    return get, put


DEG = math.pi / 180.0

UAV_PARAMS: tuple[ParamSpec, ...] = (
    _spec("FW_AIRSPD_MIN", 1.0, 1000.0, _param_attr("v_min_m_s")),
    _spec("FW_AIRSPD_MAX", 1.0, 1000.0, _param_attr("v_max_m_s")),
    _spec("FW_AIRSPD_TRIM", 1.0, 1000.0, _fleet_attr("cruise_speed_m_s")),
    _spec("FW_R_LIM", 1.0, 89.0, _param_attr("bank_max_rad", DEG)),
    _spec("FW_P_LIM_MAX", 1.0, 89.0, _param_attr("flight_path_max_rad", DEG)),
    _spec("FW_N_MAX", 1.01, 20.0, _param_attr("load_factor_max")),
    _spec("FW_THR_MAX_N", 0.0, 1e8, _param_attr("thrust_max_n")),
    _spec("FW_TURN_R_MIN", 0.0, 1e5, _turn_radius()),
    _spec("VV_OMEGA_V", 1e-3, 100.0, _param_attr("omega_v_1_s")),
    _spec("VV_OMEGA_GAM", 1e-3, 100.0, _param_attr("omega_gamma_1_s")),
    _spec("VV_OMEGA_CHI", 1e-3, 100.0, _param_attr("omega_chi_1_s")),
    _spec("VV_CHI_RATE", 1e-3, 10.0, _param_attr("chi_rate_max_rad_s")),
    _spec("VV_GAM_RATE", 1e-3, 10.0, _param_attr("gamma_rate_max_rad_s")),
    _spec("SIM_MASS_KG", 0.1, 1e7, _param_attr("mass_kg")),
    _spec("SIM_WING_AREA", 1e-3, 1e4, _param_attr("wing_area_m2")),
    _spec("SIM_CD0", 0.0, 1.0, _param_attr("cd0")),
    _spec("SIM_K_IND", 0.0, 10.0, _param_attr("k_induced")),
    _spec("SIM_RHO", 0.01, 2.0, _param_attr("air_density_kg_m3")),
    _spec("NAV_LOITER_RAD", 1.0, 1e5, _fleet_attr("loiter_radius_m")),
    _spec("NAV_ACC_RAD", 0.1, 1e5, _fleet_attr("acceptance_radius_m")),
    _spec("MIS_TAKEOFF_ALT", 1.0, 1e5, _fleet_attr("takeoff_alt_m")),
    _spec("RTL_RETURN_ALT", 0.0, 1e5, _fleet_attr("rtl_alt_m")),
    _spec("COM_OF_LOSS_T", 0.05, 60.0, _fleet_attr("offboard_loss_s")),
    _spec("COM_DL_LOSS_T", 0.1, 3600.0, _fleet_attr("gcs_timeout_s")),
    _spec("NAV_DLL_ACT", 0.0, 1.0, _fleet_attr("failsafe_action")),
    _spec("FOL_RADIUS", 1.0, 1e5, _fleet_attr("follow_radius_m")),
    _spec("FOL_CTR_TOUT", 0.1, 3600.0, _fleet_attr("centre_timeout_s")),
)

UGV_PARAMS: tuple[ParamSpec, ...] = (
    _spec("GND_SPEED_MAX", 0.01, 1000.0, _fleet_attr("speed_max_m_s")),
    _spec("GND_ACCEL_MAX", 0.01, 1000.0, _fleet_attr("accel_max_m_s2")),
    _spec("GND_SPEED_TRIM", 0.01, 1000.0, _fleet_attr("cruise_speed_m_s")),
    _spec("NAV_ACC_RAD", 0.01, 1e5, _fleet_attr("acceptance_radius_m")),
    _spec("COM_OF_LOSS_T", 0.05, 60.0, _fleet_attr("offboard_loss_s")),
    _spec("COM_DL_LOSS_T", 0.1, 3600.0, _fleet_attr("gcs_timeout_s")),
    ParamSpec("SEQ_N_TAU", 1.0, 64.0, lambda f, i: float(f.buffer.n_tau)),
)

INTEGER_PARAMS = frozenset({"NAV_DLL_ACT", "SYSID_THISMAV", "SEQ_N_TAU"})


class ParamTable:
    """One vehicle's parameters: ordered names for PARAM_VALUE indices, checked sets."""

    def __init__(self, specs: tuple[ParamSpec, ...], fleet: Any, index: int, sysid: int) -> None:
        sysid_spec = ParamSpec("SYSID_THISMAV", 1.0, 255.0, lambda f, i: float(sysid))
        self.specs = (*specs, sysid_spec)
        self.by_name = {s.name: k for k, s in enumerate(self.specs)}
        self.fleet = fleet
        self.index = index

    def __len__(self) -> int:
        return len(self.specs)

    def name(self, k: int) -> str:
        """Name at index k."""
        return self.specs[k].name

    def value(self, k: int) -> float:
        """Current value at index k."""
        return self.specs[k].get(self.fleet, self.index)

    def find(self, name: str) -> int | None:
        """Index of a name (None if unknown)."""
        return self.by_name.get(name)

    def set(self, name: str, value: float) -> tuple[int | None, str]:
        """Set a parameter; returns (index or None, rejection reason or '')."""
        k = self.find(name)
        if k is None:
            return None, f"unknown parameter {name}"
        spec = self.specs[k]
        if spec.set is None:
            return k, f"{name} is read-only"
        if not math.isfinite(value) or not spec.lo <= value <= spec.hi:
            return k, f"{name}={value} outside [{spec.lo}, {spec.hi}]"
        if name in INTEGER_PARAMS:
            value = float(round(value))
        fleet, i = self.fleet, self.index
        if name == "FW_AIRSPD_MIN" and value >= fleet.params.v_max_m_s[i]:
            return k, "FW_AIRSPD_MIN must stay below FW_AIRSPD_MAX"
        if name == "FW_AIRSPD_MAX" and value <= fleet.params.v_min_m_s[i]:
            return k, "FW_AIRSPD_MAX must stay above FW_AIRSPD_MIN"
        spec.set(fleet, i, value)
        return k, ""

"""Which (link, sysid) each simulated vehicle gets; MAVLink system ids are one byte.

Vehicles are numbered globally, UAVs first, then UGVs. When every `sysid_base + i` fits in a byte,
the two ranges do not overlap and the fleet has at most 250 vehicles, all share link 0 with
their configured ids. Otherwise the fleet is cut into chunks of 250: link L (sending to
gcs_port + L) carries global indices 250 L .. 250 L + 249 with sysid = 1 + index % 250.
"""

from __future__ import annotations

from dataclasses import dataclass

LINK_CAPACITY = 250


@dataclass(frozen=True, slots=True)
class VehicleSlot:
    """Identity of one simulated vehicle."""

    index: int  # global index (API port = api_base_port + index)
    kind: str  # "uav" or "ugv"
    kind_index: int  # row in its fleet's arrays
    sysid: int
    link: int


def assign_vehicles(
    n_uav: int, uav_sysid_base: int, n_ugv: int, ugv_sysid_base: int
) -> list[VehicleSlot]:
    """Slots for every vehicle, following the module's rule."""
    kinds = [("uav", k) for k in range(n_uav)] + [("ugv", k) for k in range(n_ugv)]
    uav_ids = set(range(uav_sysid_base, uav_sysid_base + n_uav))
    ugv_ids = set(range(ugv_sysid_base, ugv_sysid_base + n_ugv))
    fits = (
        len(kinds) <= LINK_CAPACITY
        and (n_uav == 0 or uav_sysid_base + n_uav - 1 <= 255)
        and (n_ugv == 0 or ugv_sysid_base + n_ugv - 1 <= 255)
        and not (uav_ids & ugv_ids)
    )
    slots = []
    for g, (kind, k) in enumerate(kinds):
        if fits:
            base = uav_sysid_base if kind == "uav" else ugv_sysid_base
            slots.append(VehicleSlot(g, kind, k, base + k, 0))
        else:
            slots.append(VehicleSlot(g, kind, k, 1 + g % LINK_CAPACITY, g // LINK_CAPACITY))
    return slots

"""The live fleet as a text table (the demo's terminal view and the gcs command's log)."""

from __future__ import annotations

from collections.abc import Iterable

from gcs.domain.state import VehicleState

HEADER = (
    f"{'id':>7} {'type':<4} {'mode':<13} {'arm':<3} {'link':<9} {'north_m':>9} {'east_m':>9} "
    f"{'alt_m':>7} {'speed_m_s':>9} {'batt':>5} {'seen_s':>6}"
)


def render_fleet(states: Iterable[VehicleState], now_s: float) -> str:
    """One line per vehicle, sorted by (link, sysid); positions in local NED."""
    lines = [HEADER, "-" * len(HEADER)]
    for s in sorted(states, key=lambda v: (v.id.link, v.id.sysid)):
        if s.pos_ned_m is not None and s.vel_ned_m_s is not None:
            n, e, d = s.pos_ned_m
            vn, ve, vd = s.vel_ned_m_s
            pos = f"{n:9.1f} {e:9.1f} {-d:7.1f} {(vn * vn + ve * ve + vd * vd) ** 0.5:9.1f}"
        else:
            pos = f"{'-':>9} {'-':>9} {'-':>7} {'-':>9}"
        batt = f"{s.battery_remaining_pct:4d}%" if s.battery_remaining_pct is not None else "    -"
        seen = now_s - s.last_heartbeat_s
        lines.append(
            f"{s.id!s:>7} {s.kind.value:<4} {s.mode[:13]:<13} {'yes' if s.armed else 'no':<3} "
            f"{s.link_state.value + ('!' if s.duplicate else ''):<9} {pos} {batt} {seen:6.1f}"
        )
    return "\n".join(lines)

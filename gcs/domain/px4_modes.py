"""PX4 custom flight modes as MAVLink carries them (HEARTBEAT.custom_mode = main<<16 | sub<<24).

Only the modes our vehicles implement are listed; names follow QGroundControl's.
"""

from __future__ import annotations

from enum import IntEnum


class Px4Main(IntEnum):
    """PX4_CUSTOM_MAIN_MODE."""

    MANUAL = 1
    ALTCTL = 2
    POSCTL = 3
    AUTO = 4
    ACRO = 5
    OFFBOARD = 6
    STABILIZED = 7


class Px4AutoSub(IntEnum):
    """PX4_CUSTOM_SUB_MODE_AUTO."""

    READY = 1
    TAKEOFF = 2
    LOITER = 3  # "Hold" on rovers
    MISSION = 4
    RTL = 5
    LAND = 6
    FOLLOW_TARGET = 8
    PRECLAND = 9


MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1


def encode(main: int, sub: int = 0) -> int:
    """custom_mode word for a (main, sub) pair."""
    return (int(main) << 16) | (int(sub) << 24)


def decode(custom_mode: int) -> tuple[int, int]:
    """(main, sub) from a custom_mode word."""
    return (custom_mode >> 16) & 0xFF, (custom_mode >> 24) & 0xFF


MODE_NAMES: dict[tuple[int, int], str] = {
    (Px4Main.MANUAL, 0): "MANUAL",
    (Px4Main.POSCTL, 0): "POSCTL",
    (Px4Main.OFFBOARD, 0): "OFFBOARD",
    (Px4Main.AUTO, Px4AutoSub.READY): "READY",
    (Px4Main.AUTO, Px4AutoSub.TAKEOFF): "TAKEOFF",
    (Px4Main.AUTO, Px4AutoSub.LOITER): "HOLD",
    (Px4Main.AUTO, Px4AutoSub.MISSION): "MISSION",
    (Px4Main.AUTO, Px4AutoSub.RTL): "RTL",
    (Px4Main.AUTO, Px4AutoSub.LAND): "LAND",
    (Px4Main.AUTO, Px4AutoSub.FOLLOW_TARGET): "FOLLOW_TARGET",
}
NAME_TO_MODE: dict[str, tuple[int, int]] = {v: k for k, v in MODE_NAMES.items()}


def mode_name(custom_mode: int) -> str:
    """Human name for a custom_mode word ('UNKNOWN(main,sub)' if not one of ours)."""
    main, sub = decode(custom_mode)
    name = MODE_NAMES.get((main, sub))
    if name is None and main != Px4Main.AUTO:
        name = MODE_NAMES.get((main, 0))
    return name or f"UNKNOWN({main},{sub})"

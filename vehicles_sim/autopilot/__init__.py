"""Onboard autopilot: velocity-vector loop, guidance laws, modes, buffers, missions, parameters."""

from vehicles_sim.autopilot.velocity_vector import (
    ned_velocity_to_vector,
    turn_rate_limit_rad_s,
    vector_to_ned_velocity,
    velocity_vector_control,
)

__all__ = [
    "ned_velocity_to_vector",
    "turn_rate_limit_rad_s",
    "vector_to_ned_velocity",
    "velocity_vector_control",
]

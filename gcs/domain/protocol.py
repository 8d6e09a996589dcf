"""MAVLink facts both ends of the fleet link rely on (control center and simulated vehicles).

Each limit here is a property of a message's wire format or a standard bit pattern; writing it
once keeps the sender and the receiver from drifting apart.
"""

from __future__ import annotations

# SET_POSITION_TARGET_LOCAL_NED.type_mask: bit set = field ignored (POSITION_TARGET_TYPEMASK).
# Velocity only: ignore x, y, z, ax, ay, az, yaw, yaw rate (MAVLink's "velocity setpoint").
VELOCITY_MASK = 0b0000_1101_1100_0111
# Velocity and acceleration (feed-forward) only: what a stock autopilot takes for a rover plan.
VELOCITY_ACCEL_MASK = 0b0000_1100_0000_0111
POSITION_MASK = 0b0000_1101_1111_1000

# SWARM_ACCEL_SEQUENCE carries at most this many accelerations (gcs/link/dialect/swarmgcs.xml).
MAX_SEQUENCE_ELEMENTS = 8

# FOLLOW_TARGET.est_capabilities: position | velocity.
FOLLOW_POS_VEL = 0b11

# SWARM_SEARCH_OBS carries at most this many observed cells per part.
SEARCH_OBS_CELLS = 60

"""Vehicle dynamics: pure numpy, vectorized over all vehicles of a kind, fixed simulated step."""

from vehicles_sim.dynamics.uav import (
    UavParams,
    drag_n,
    step_uav,
    uav_derivatives,
)
from vehicles_sim.dynamics.ugv import step_ugv

__all__ = ["UavParams", "drag_n", "step_uav", "step_ugv", "uav_derivatives"]

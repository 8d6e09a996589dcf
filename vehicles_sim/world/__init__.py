"""Ground truth for the search mission (6.3): targets, threat zones, sensors."""

from vehicles_sim.world.world import World

__all__ = ["World"]

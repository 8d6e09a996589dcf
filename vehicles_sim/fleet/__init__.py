"""Vehicle fleets: all vehicles of a kind in numpy arrays, stepped together, commanded singly."""

from vehicles_sim.fleet.base import Event, FleetBase
from vehicles_sim.fleet.uav import UavFleet
from vehicles_sim.fleet.ugv import UgvFleet

__all__ = ["Event", "FleetBase", "UavFleet", "UgvFleet"]

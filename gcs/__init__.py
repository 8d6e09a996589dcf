"""swarmgcs control center: MAVLink link, fleet services, cooperative planners, faces."""

__version__ = "0.1.0"

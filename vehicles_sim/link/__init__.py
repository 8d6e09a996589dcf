"""The simulator's MAVLink side: one endpoint per vehicle over the fleet arrays.

Layering: link imports fleet, params, netem and the framing/telemetry helpers; it never imports
the runner, which composes fleets, links and the pacing loop.
"""

"""The simulator's MAVLink side: one endpoint per vehicle over the fleet arrays.

Layering: link imports fleet, autopilot.mission, params, netem and assignment (all below it);
it never imports the runner, which builds the shared `context.LinkServices` and composes
fleets, links and the pacing loop.
"""

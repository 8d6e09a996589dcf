"""End-to-end runs of the real processes over MAVLink."""

# The search runs time-scaled at x40. Every timeout is simulated time, so the defaults (offboard
# loss 0.5 s, GCS failsafe and liveness a few seconds) would be 12-125 ms of wall clock, less
# than a loaded 2-core machine's scheduling hiccups: raise them to a few hundred milliseconds.
X40 = [
    "time_scale=40",
    "sim.physics_hz=10",
    "sim.offboard_loss_s=10",
    "link.gcs_failsafe_timeout_s=40",
    "link.heartbeat_timeout_s=40",
]

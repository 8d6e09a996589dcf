"""Simulated MAVLink vehicles: UGV double integrators and fixed-wing 3-DOF UAVs, PX4-like."""

"""Slip controller and Kalman adhesion estimator: pure algorithms and thin stateful shells (no CAN)."""

"""Pose estimation: wheel odometry (and, with navigation, scan-to-map correction)."""

from tnapf_sim.localization.odometry import WheelOdometry

__all__ = ["WheelOdometry"]

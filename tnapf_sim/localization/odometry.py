"""Wheel odometry from encoder ticks, integrated the way a differential-drive base driver does."""

from __future__ import annotations

import math

from tnapf_sim.types import Pose2D, wrap_angle


class WheelOdometry:
    """Integrates left/right encoder tick counts into a pose in the ``odom`` frame.

    Each update turns the tick increments into wheel travel, then moves the pose along the exact
    circular arc those travels describe (a straight segment when they are equal), so the
    integration itself adds no error however coarse the update rate is.

    Args:
        wheel_radius: driven wheel radius (m).
        wheel_separation: distance between the wheel contact points (m).
        ticks_per_revolution: encoder ticks per wheel turn (Kobuki: 2578.33).
        initial: pose of the robot when the counts were ``initial_ticks``.
        initial_ticks: encoder counts (left, right) at ``initial``.
    """

    def __init__(
        self,
        wheel_radius: float,
        wheel_separation: float,
        ticks_per_revolution: float,
        initial: Pose2D | None = None,
        initial_ticks: tuple[int, int] = (0, 0),
    ) -> None:
        for name, value in (
            ("wheel_radius", wheel_radius),
            ("wheel_separation", wheel_separation),
            ("ticks_per_revolution", ticks_per_revolution),
        ):
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a positive number, got {value}")
        self.metres_per_tick = 2.0 * math.pi * wheel_radius / ticks_per_revolution
        self.wheel_separation = wheel_separation
        self.pose = initial if initial is not None else Pose2D(0.0, 0.0, 0.0)
        self.distance = 0.0  # path length of the robot centre according to the wheels
        self._ticks = initial_ticks

    def update(self, left_ticks: int, right_ticks: int) -> Pose2D:
        """Advance to new absolute tick counts and return the new pose."""
        dl = (left_ticks - self._ticks[0]) * self.metres_per_tick
        dr = (right_ticks - self._ticks[1]) * self.metres_per_tick
        self._ticks = (left_ticks, right_ticks)
        ds = 0.5 * (dl + dr)
        dyaw = (dr - dl) / self.wheel_separation
        x, y, yaw = self.pose.x, self.pose.y, self.pose.yaw
        if abs(dyaw) < 1e-12:
            x += ds * math.cos(yaw)
            y += ds * math.sin(yaw)
        else:
            radius = ds / dyaw
            x += radius * (math.sin(yaw + dyaw) - math.sin(yaw))
            y -= radius * (math.cos(yaw + dyaw) - math.cos(yaw))
        self.pose = Pose2D(x, y, wrap_angle(yaw + dyaw))
        self.distance += abs(ds)
        return self.pose

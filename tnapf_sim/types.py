"""Plain values handed between stages: poses, twists and laser scans (REP-103 frames, SI units)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle: float) -> float:
    """Angle in radians wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2D:
    """Planar pose: position (m) and heading yaw (rad, counter-clockwise from +x)."""

    x: float
    y: float
    yaw: float = 0.0

    def distance_to(self, other: Pose2D) -> float:
        return math.hypot(self.x - other.x, self.y - other.y)

    def compose(self, delta: Pose2D) -> Pose2D:
        """This pose followed by ``delta`` expressed in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            self.x + c * delta.x - s * delta.y,
            self.y + s * delta.x + c * delta.y,
            wrap_angle(self.yaw + delta.yaw),
        )

    def relative_to(self, base: Pose2D) -> Pose2D:
        """This pose expressed in the frame of ``base`` (the inverse of :meth:`compose`)."""
        c, s = math.cos(base.yaw), math.sin(base.yaw)
        dx, dy = self.x - base.x, self.y - base.y
        return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(self.yaw - base.yaw))

    def as_array(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])


@dataclass(frozen=True)
class Twist2D:
    """Planar velocity command in the robot frame: forward speed v (m/s), turn rate omega (rad/s)."""

    v: float = 0.0
    omega: float = 0.0


@dataclass(frozen=True, eq=False)
class Scan:
    """One 360-degree laser scan, laid out like ROS ``sensor_msgs/LaserScan``.

    ``ranges`` follow REP-117: a valid return is a finite range in [range_min, range_max];
    ``+inf`` means nothing was hit within range_max, ``-inf`` a return closer than range_min, and
    ``nan`` a dropped beam. ``valid`` is the mask of finite in-range returns, so consumers never
    mistake "nothing there" for "wall at 12 m".

    Attributes:
        time: simulated time of the scan (s).
        angles: beam angles in the sensor frame (rad), increasing counter-clockwise.
        ranges: measured ranges (m), float64.
        valid: boolean mask of usable returns.
        range_min: shortest range the sensor reports (m).
        range_max: longest range the sensor reports (m).
    """

    time: float
    angles: np.ndarray
    ranges: np.ndarray
    valid: np.ndarray
    range_min: float
    range_max: float

    def __post_init__(self) -> None:
        angles = np.asarray(self.angles, dtype=float)
        ranges = np.asarray(self.ranges, dtype=float)
        valid = np.asarray(self.valid, dtype=bool)
        if not (angles.ndim == ranges.ndim == valid.ndim == 1) or not (
            angles.shape == ranges.shape == valid.shape
        ):
            raise ValueError(
                f"scan angles, ranges and valid must be 1-D and equally long, got shapes "
                f"{angles.shape}, {ranges.shape}, {valid.shape}"
            )
        for name, arr in (("angles", angles), ("ranges", ranges), ("valid", valid)):
            arr = arr.copy() if arr.flags.writeable else arr
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return self.ranges.shape[0]

    def points(self) -> np.ndarray:
        """Valid returns as ``(N, 2)`` points in the sensor frame."""
        r = self.ranges[self.valid]
        a = self.angles[self.valid]
        return np.column_stack((r * np.cos(a), r * np.sin(a)))

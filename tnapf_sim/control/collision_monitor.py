"""A collision monitor in the manner of Nav2's: stop when the lidar sees something in the way."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tnapf_sim.types import Scan, Twist2D


@dataclass(frozen=True)
class CollisionMonitorConfig:
    """Attributes:
    robot_radius: the base's radius (m); the lidar sits at its centre.
    stop_margin: a return in the robot's way (ahead of it in the direction of travel, within the
        base's width) and closer than robot_radius + stop_margin stops it: Nav2's "stop" polygon,
        here the front half of a disc cut to the robot's width, so a wall beside the robot while
        it passes a door does not stop it.
    min_points: returns needed inside the zone (Nav2's min_points), so a single noisy beam does
        not stop the robot.
    """

    robot_radius: float = 0.176
    stop_margin: float = 0.05
    min_points: int = 3

    def __post_init__(self) -> None:
        if not (math.isfinite(self.robot_radius) and self.robot_radius > 0 and self.stop_margin >= 0):
            raise ValueError("collision monitor: robot_radius must be positive and stop_margin non-negative")
        if not isinstance(self.min_points, int) or self.min_points < 1:
            raise ValueError(
                f"collision monitor: min_points must be a positive integer, got {self.min_points}"
            )


def must_stop(scan: Scan, command: Twist2D, config: CollisionMonitorConfig) -> bool:
    """Whether the command drives towards a return inside the stop zone (turning on the spot never
    does: the base is a disc)."""
    if abs(command.v) < 1e-6:
        return False
    pts = scan.points()
    if len(pts) == 0:
        return False
    zone = config.robot_radius + config.stop_margin
    ahead = pts[:, 0] * math.copysign(1.0, command.v) > 0.0
    in_width = np.abs(pts[:, 1]) < config.robot_radius
    near = np.hypot(pts[:, 0], pts[:, 1]) < zone
    return int(np.count_nonzero(ahead & in_width & near)) >= config.min_points

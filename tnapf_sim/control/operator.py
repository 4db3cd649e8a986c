"""A scripted operator: drives through waypoints the way a person with a joystick would.

It turns on the spot towards the next waypoint when it points far away from it, otherwise drives
at a cruise speed while steering towards it, slows down on the last approach and stops within a
tolerance. It is for mapping routes and tests; path tracking for navigation is the pure-pursuit
controller's job.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from tnapf_sim.config_tree import require_positive
from tnapf_sim.types import Pose2D, Twist2D, wrap_angle


@dataclass(frozen=True)
class OperatorConfig:
    """Attributes:
    cruise_speed: forward speed between waypoints (m/s).
    turn_speed: top turn rate (rad/s).
    turn_in_place: heading error (rad) above which the operator stops and turns on the spot.
    heading_gain: turn rate per radian of heading error while driving (1/s).
    pass_radius: distance (m) at which an intermediate waypoint counts as passed.
    tolerance: distance (m) from the last waypoint that ends the route.
    approach_distance: distance (m) over which the speed ramps down before the last waypoint.
    """

    cruise_speed: float = 0.3
    turn_speed: float = 1.0
    turn_in_place: float = 0.6
    heading_gain: float = 2.0
    pass_radius: float = 0.2
    tolerance: float = 0.03
    approach_distance: float = 0.4

    def __post_init__(self) -> None:
        require_positive("operator", self, *vars(self))


class WaypointOperator:
    """Commands a twist from the current pose; ``done`` once the last waypoint is reached."""

    def __init__(
        self, waypoints: Sequence[tuple[float, float]], config: OperatorConfig | None = None
    ) -> None:
        if not waypoints:
            raise ValueError("a route needs at least one waypoint")
        self.waypoints = [(float(x), float(y)) for x, y in waypoints]
        self.config = config or OperatorConfig()
        self.index = 0
        self.done = False

    def compute_command(self, pose: Pose2D) -> Twist2D:
        cfg = self.config
        last = len(self.waypoints) - 1
        while True:
            tx, ty = self.waypoints[self.index]
            dist = math.hypot(tx - pose.x, ty - pose.y)
            if self.index < last and dist < cfg.pass_radius:
                self.index += 1
                continue
            break
        if self.index == last and dist < cfg.tolerance:
            self.done = True
        if self.done:
            return Twist2D()
        error = wrap_angle(math.atan2(ty - pose.y, tx - pose.x) - pose.yaw)
        omega = max(-cfg.turn_speed, min(cfg.turn_speed, cfg.heading_gain * error))
        if abs(error) > cfg.turn_in_place:
            return Twist2D(0.0, omega)
        speed = cfg.cruise_speed
        if self.index == last:
            speed = min(speed, max(0.05, cfg.cruise_speed * dist / cfg.approach_distance))
        return Twist2D(speed * math.cos(error), omega)

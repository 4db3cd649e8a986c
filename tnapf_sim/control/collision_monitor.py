"""A collision monitor in the manner of Nav2's: stop when the lidar sees something in the way."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tnapf_sim.config_tree import require_count, require_non_negative, require_positive
from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.types import Footprint, Scan, Twist2D


@dataclass(frozen=True)
class CollisionMonitorConfig:
    """The monitor's zones; the robot's size comes with each call.

    Attributes:
    robot_radius: the base's radius (m) used when a call is given no ``footprint``; kept for old
        callers. Pass the robot's footprint (``RobotConfig.footprint``) to the checks instead, so
        the zones follow the robot being driven; the lidar sits at its centre.
    stop_margin: a return in the robot's way (ahead of it in the direction of travel, within the
        base's width) and closer than robot_radius + stop_margin stops it: Nav2's "stop" polygon,
        here the front half of a disc cut to the robot's width, so a wall beside the robot while
        it passes a door does not stop it.
    min_points: returns needed inside the zone (Nav2's min_points), so a single noisy beam does
        not stop the robot.
    slowdown_margin / slowdown_speed: Nav2's "slowdown" polygon: a return in the robot's way
        closer than robot_radius + slowdown_margin caps the speed at slowdown_speed, so that the
        stop zone is met slowly enough to stop in (0.15 m/s brakes in 3 cm at 0.36 m/s^2; from
        the 0.5 m/s cruise the robot needs 35 cm and touched a box the map did not know).
    source_timeout: a scan older than this (s) is not trusted and the robot stands, as Nav2's
        collision monitor blocks on stale sources (source_timeout with block_if_invalid). At
        cruise speed the robot covers the slowdown zone's 0.6 m in 1.2 s; this is half that,
        and above the 0.18 s between scans plus a 0.4 s late driver. Measured: with scans 0.8 s
        late the robot drove on and hit walls.
    """

    robot_radius: float = KOBUKI_RADIUS
    stop_margin: float = 0.05
    min_points: int = 3
    slowdown_margin: float = 0.6
    slowdown_speed: float = 0.15
    source_timeout: float = 0.6

    def __post_init__(self) -> None:
        require_positive("monitor", self, "robot_radius")
        require_non_negative("monitor", self, "stop_margin")
        require_positive("monitor", self, "source_timeout")
        require_count("monitor", self, "min_points")


def zone_radius(config: CollisionMonitorConfig, footprint: Footprint | float | None = None) -> float:
    """The radius (m) the zones are drawn around: the footprint's circumscribed radius (its own
    radius for a disc), a radius given as a number, or else ``config.robot_radius``."""
    if footprint is None:
        return config.robot_radius
    if isinstance(footprint, Footprint):
        return footprint.circumscribed_radius
    radius = float(footprint)
    if not math.isfinite(radius) or radius <= 0:
        raise ValueError(
            f"monitor: the robot's radius must be a positive number of metres, got {footprint!r}"
        )
    return radius


def _in_way(scan: Scan, command: Twist2D, radius: float, reach: float) -> int:
    pts = scan.points()
    if len(pts) == 0:
        return 0
    ahead = pts[:, 0] * math.copysign(1.0, command.v) > 0.0
    in_width = np.abs(pts[:, 1]) < radius
    near = np.hypot(pts[:, 0], pts[:, 1]) < reach
    return int(np.count_nonzero(ahead & in_width & near))


def slow_down(
    scan: Scan, command: Twist2D, config: CollisionMonitorConfig, footprint: Footprint | float | None = None
) -> Twist2D:
    """The command, with its speed capped (curvature kept) when something is in the way ahead;
    ``footprint`` as in :func:`zone_radius`."""
    if abs(command.v) <= config.slowdown_speed:
        return command
    radius = zone_radius(config, footprint)
    if _in_way(scan, command, radius, radius + config.slowdown_margin) < config.min_points:
        return command
    scale = config.slowdown_speed / abs(command.v)
    return Twist2D(command.v * scale, command.omega * scale)


def must_stop(
    scan: Scan, command: Twist2D, config: CollisionMonitorConfig, footprint: Footprint | float | None = None
) -> bool:
    """Whether the command drives towards a return inside the stop zone (turning on the spot never
    does: the base is a disc); ``footprint`` as in :func:`zone_radius`."""
    if abs(command.v) < 1e-6:
        return False
    radius = zone_radius(config, footprint)
    return _in_way(scan, command, radius, radius + config.stop_margin) >= config.min_points

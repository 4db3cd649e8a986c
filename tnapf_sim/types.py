"""Plain values handed between stages: poses, twists, laser scans and the robot's footprint
(REP-103 frames, SI units)."""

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


def _sign0(v: float) -> float:
    return 0.0 if v == 0 else math.copysign(1.0, v)


def _segment_distance(ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the origin to the segment a-b."""
    dx, dy = bx - ax, by - ay
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq == 0 else min(1.0, max(0.0, -(ax * dx + ay * dy) / length_sq))
    return math.hypot(ax + t * dx, ay + t * dy)


def _contains_origin(points: tuple[tuple[float, float], ...]) -> bool:
    """Whether the origin lies strictly inside the polygon (crossing count)."""
    inside = False
    n = len(points)
    for i in range(n):
        (x0, y0), (x1, y1) = points[i], points[(i + 1) % n]
        if (y0 > 0) != (y1 > 0) and x0 - y0 * (x1 - x0) / (y1 - y0) > 0:
            inside = not inside
    on_edge = any(_segment_distance(*points[i], *points[(i + 1) % n]) < 1e-12 for i in range(n))
    return inside and not on_edge


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class Footprint:
    """The robot's outline in its own frame, named as Nav2's costmap names it.

    Either a circle (``robot_radius``) or a polygon (``footprint``: at least three ``(x, y)``
    points in the robot frame, around its centre), grown by ``footprint_padding``. The robot's
    configuration holds its unpadded footprint (the body the collision monitor and figures use);
    a costmap pads it with its own ``footprint_padding``.

    A circle's padded radius is ``robot_radius + footprint_padding``, the exact disc (Nav2 turns a
    radius into a 16-gon before padding; we do not approximate). A polygon is padded as Nav2's
    ``padFootprint`` does, each vertex moved ``footprint_padding`` outwards along x and along y by
    the sign of its coordinate, and its radii are those of Nav2's ``calculateMinAndMaxDistances``:
    ``inscribed_radius`` the least distance from the centre to the padded polygon's edges,
    ``circumscribed_radius`` the greatest distance to its vertices.

    Raises:
        ValueError: neither or both shapes given, a radius or padding that is not a finite
            non-negative number, fewer than three points, or a polygon the centre is not inside;
            the message names the key (``config_tree.build`` turns it into a ConfigError
            with the key path in front).
    """

    robot_radius: float | None = None
    footprint: tuple[tuple[float, float], ...] | None = None
    footprint_padding: float = 0.0

    def __post_init__(self) -> None:
        if (self.robot_radius is None) == (self.footprint is None):
            raise ValueError(
                "footprint: give either robot_radius or footprint (a polygon), not both or neither"
            )
        pad = self.footprint_padding
        # a negative padding shrinks what the planners see below the robot (a study of how the
        # drive's own checks cope); it may not shrink the footprint to nothing
        if not _is_number(pad):
            raise ValueError(f"footprint_padding must be a number of metres, got {pad!r}")
        object.__setattr__(self, "footprint_padding", float(pad))
        if self.robot_radius is not None:
            r = self.robot_radius
            if not _is_number(r) or r <= 0:
                raise ValueError(f"robot_radius must be a positive number of metres, got {r!r}")
            object.__setattr__(self, "robot_radius", float(r))
            if r + pad <= 0:
                raise ValueError(f"footprint_padding {pad:g} m leaves nothing of the {r:g} m robot_radius")
            return
        points = self._parse_points(self.footprint)
        object.__setattr__(self, "footprint", points)
        if not _contains_origin(self.padded_points()):
            raise ValueError(f"footprint must enclose the robot's centre (0, 0), got {list(points)}")

    @staticmethod
    def _parse_points(value) -> tuple[tuple[float, float], ...]:
        try:
            points = tuple((float(x), float(y)) for x, y in value)
        except (TypeError, ValueError):
            raise ValueError(f"footprint must be a list of (x, y) points in metres, got {value!r}") from None
        if len(points) < 3 or not all(math.isfinite(v) for p in points for v in p):
            raise ValueError(f"footprint must list at least three finite (x, y) points, got {value!r}")
        return points

    @property
    def is_circle(self) -> bool:
        return self.robot_radius is not None

    def padded_points(self) -> tuple[tuple[float, float], ...]:
        """The padded polygon's vertices (a polygon footprint only)."""
        if self.footprint is None:
            raise ValueError("a circular footprint has no vertices; use its radii")
        p = self.footprint_padding
        return tuple((x + _sign0(x) * p, y + _sign0(y) * p) for x, y in self.footprint)

    @property
    def inscribed_radius(self) -> float:
        """Radius (m) of the largest circle about the centre inside the padded footprint."""
        if self.robot_radius is not None:
            return self.robot_radius + self.footprint_padding
        pts = self.padded_points()
        n = len(pts)
        # Nav2 takes the vertices too; an edge is never farther than its ends, so they never win
        return min(_segment_distance(*pts[i], *pts[(i + 1) % n]) for i in range(n))

    @property
    def circumscribed_radius(self) -> float:
        """Radius (m) of the smallest circle about the centre holding the padded footprint."""
        if self.robot_radius is not None:
            return self.robot_radius + self.footprint_padding
        return max(math.hypot(x, y) for x, y in self.padded_points())

    def with_padding(self, footprint_padding: float) -> Footprint:
        """The same outline with another padding (replacing, not adding to, its own)."""
        return Footprint(self.robot_radius, self.footprint, footprint_padding)

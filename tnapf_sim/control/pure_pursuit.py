"""A path follower in the manner of Nav2's Regulated Pure Pursuit, and a goal checker apart from it.

Defaults are Nav2's (nav2_regulated_pure_pursuit_controller) except the lookahead; see
docs/navigation.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tnapf_sim.config_tree import require_positive
from tnapf_sim.types import Pose2D, Twist2D


@dataclass(frozen=True)
class PurePursuitConfig:
    """Attributes (Nav2 parameter names):
    desired_linear_vel: cruise speed (m/s).
    lookahead_dist: carrot distance (m) when the lookahead is not velocity-scaled. Nav2's default
        is 0.6; here 0.4, because pure pursuit cuts a corner by a fair share of the lookahead and
        the paths keep only 7 cm beyond the robot's radius (measured: with 0.6 the robot grazed
        the office's door post in one of three seeds; with 0.4 the least clearance was 6 cm).
    min_lookahead_dist / max_lookahead_dist / lookahead_time: bounds and time gain of the
        velocity-scaled lookahead (used when use_velocity_scaled_lookahead_dist).
    use_rotate_to_heading / rotate_to_heading_min_angle / rotate_to_heading_angular_vel: turn on
        the spot when the carrot is more than this angle (rad) off the heading.
    max_angular_accel: limit on turn-rate changes while rotating to heading (rad/s^2).
    approach_velocity_scaling_dist / min_approach_linear_velocity: slow down linearly over the
        last metres of the path, to no less than this speed.
    use_regulated_linear_velocity_scaling / regulated_linear_scaling_min_radius /
        regulated_linear_scaling_min_speed: slow down on curves tighter than that radius.
    """

    desired_linear_vel: float = 0.5
    lookahead_dist: float = 0.4
    min_lookahead_dist: float = 0.3
    max_lookahead_dist: float = 0.9
    lookahead_time: float = 1.5
    use_velocity_scaled_lookahead_dist: bool = False
    use_rotate_to_heading: bool = True
    rotate_to_heading_min_angle: float = 0.785
    rotate_to_heading_angular_vel: float = 1.8
    max_angular_accel: float = 3.2
    approach_velocity_scaling_dist: float = 0.6
    min_approach_linear_velocity: float = 0.05
    use_regulated_linear_velocity_scaling: bool = True
    regulated_linear_scaling_min_radius: float = 0.9
    regulated_linear_scaling_min_speed: float = 0.25

    def __post_init__(self) -> None:
        require_positive("controller", self, *(k for k, v in vars(self).items() if not isinstance(v, bool)))
        if self.min_lookahead_dist > self.max_lookahead_dist:
            raise ValueError("controller.min_lookahead_dist must not exceed max_lookahead_dist")


def _closest_on_segments(p, a, b) -> tuple[np.ndarray, np.ndarray]:
    """The points of segments ``a[k]``-``b[k]`` (``(K, 2)``) nearest to ``p``, and their distances,
    in one numpy pass: a call per segment cost 1.4 ms a control step."""
    ab = b - a
    ap = p - a
    t = (ap[:, 0] * ab[:, 0] + ap[:, 1] * ab[:, 1]) / np.maximum(ab[:, 0] ** 2 + ab[:, 1] ** 2, 1e-12)
    q = a + np.clip(t, 0.0, 1.0)[:, None] * ab
    return q, np.hypot(p[0] - q[:, 0], p[1] - q[:, 1])


class RegulatedPurePursuit:
    """``set_path`` (world points, start to goal), then ``compute_command(pose, velocity)``."""

    def __init__(self, config: PurePursuitConfig | None = None, dt: float = 0.05) -> None:
        self.config = config or PurePursuitConfig()
        self.dt = dt
        self.path = np.zeros((0, 2))
        self._progress = 0  # index of the segment the robot was last closest to
        self._last_omega = 0.0
        self.last_carrot_distance = 0.0

    @property
    def turn_rate(self) -> float:
        """The last turn rate commanded: rotating to heading ramps from it."""
        return self._last_omega

    @turn_rate.setter
    def turn_rate(self, value: float) -> None:
        self._last_omega = value

    def set_path(self, path: np.ndarray) -> None:
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 0:
            raise ValueError("cannot follow an empty path")
        if len(path) == 1:
            path = np.vstack((path, path))
        self.path = path
        self._progress = 0
        self._last_omega = 0.0

    def reset(self) -> None:
        self.path = np.zeros((0, 2))
        self._progress = 0
        self._last_omega = 0.0

    def remaining_length(self, pose: Pose2D) -> float:
        """Path length (m) from the point closest to the robot to the end."""
        p = np.array([pose.x, pose.y])
        i = self._progress
        q = _closest_on_segments(p, self.path[i : i + 1], self.path[i + 1 : i + 2])[0][0]
        rest = np.sum(np.hypot(*np.diff(self.path[i + 1 :], axis=0).T)) if i + 2 < len(self.path) else 0.0
        return float(np.hypot(*(self.path[i + 1] - q)) + rest)

    def _advance(self, p: np.ndarray) -> None:
        """Move the progress index forward to the nearest segment (never back, so loops in the path
        cannot send the robot backwards), looking a bounded way ahead."""
        lo = self._progress
        hi = min(len(self.path) - 1, lo + 50)
        if hi <= lo:
            return
        _, dists = _closest_on_segments(p, self.path[lo:hi], self.path[lo + 1 : hi + 1])
        best_i, best_d = lo, math.inf
        for i, d in enumerate(dists.tolist(), start=lo):
            if d < best_d - 1e-9:
                best_i, best_d = i, d
        self._progress = best_i

    def _carrot(self, p: np.ndarray, lookahead: float) -> np.ndarray:
        """First point of the path, from the robot's closest point on, that is ``lookahead`` away;
        the path's end when the rest of the path is closer than that."""
        for i in range(self._progress, len(self.path) - 1):
            a, b = self.path[i], self.path[i + 1]
            if np.hypot(*(b - p)) >= lookahead:
                # the crossing of the lookahead circle on segment a-b
                d = b - a
                f = a - p
                A = np.dot(d, d)
                B = 2 * np.dot(f, d)
                C = np.dot(f, f) - lookahead**2
                disc = B * B - 4 * A * C
                if A > 0 and disc >= 0:
                    t = (-B + math.sqrt(disc)) / (2 * A)
                    if 0.0 <= t <= 1.0:
                        return a + t * d
                return b
        return self.path[-1]

    def compute_command(self, pose: Pose2D, velocity: Twist2D, lookahead: float | None = None) -> Twist2D:
        """The command towards the carrot; ``lookahead`` (m), if given, in place of the configured
        one (the driver shortens it to follow a path more tightly past a corner)."""
        cfg = self.config
        if len(self.path) == 0:
            return Twist2D()
        p = np.array([pose.x, pose.y])
        self._advance(p)
        if lookahead is None and cfg.use_velocity_scaled_lookahead_dist:
            lookahead = min(
                max(abs(velocity.v) * cfg.lookahead_time, cfg.min_lookahead_dist), cfg.max_lookahead_dist
            )
        elif lookahead is None:
            lookahead = cfg.lookahead_dist
        carrot = self._carrot(p, lookahead)
        self.last_carrot_distance = float(np.hypot(*(carrot - p)))
        dx, dy = carrot - p
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        x_r = c * dx + s * dy
        y_r = -s * dx + c * dy
        dist = math.hypot(x_r, y_r)
        remaining = self.remaining_length(pose)
        if dist < 1e-6:
            return Twist2D()
        angle = math.atan2(y_r, x_r)
        if cfg.use_rotate_to_heading and abs(angle) > cfg.rotate_to_heading_min_angle:
            target = math.copysign(cfg.rotate_to_heading_angular_vel, angle)
            step = cfg.max_angular_accel * self.dt
            omega = min(max(target, self._last_omega - step), self._last_omega + step)
            self._last_omega = omega
            return Twist2D(0.0, omega)
        curvature = 2.0 * y_r / (dist * dist)
        v = cfg.desired_linear_vel
        if cfg.use_regulated_linear_velocity_scaling and abs(curvature) > 1e-9:
            radius = 1.0 / abs(curvature)
            if radius < cfg.regulated_linear_scaling_min_radius:
                v = max(
                    v * radius / cfg.regulated_linear_scaling_min_radius,
                    cfg.regulated_linear_scaling_min_speed,
                )
        if remaining < cfg.approach_velocity_scaling_dist:
            v = min(
                v, max(cfg.min_approach_linear_velocity, v * remaining / cfg.approach_velocity_scaling_dist)
            )
        if x_r < 0:  # carrot behind (can only happen right at the end): back up onto it
            v = -min(v, cfg.min_approach_linear_velocity)
        omega = v * curvature
        self._last_omega = omega
        return Twist2D(v, omega)


def projected_positions(pose: Pose2D, command: Twist2D, horizon: float, dt: float = 0.05) -> np.ndarray:
    """Where the base goes (x, y) if it keeps ``command`` for ``horizon`` seconds, every ``dt``:
    what Nav2's pure pursuit checks against the costmap before it sends a command."""
    n = max(1, int(math.ceil(horizon / dt)))
    t = dt * np.arange(1, n + 1)
    if abs(command.omega) < 1e-9:
        return np.column_stack(
            (pose.x + command.v * t * math.cos(pose.yaw), pose.y + command.v * t * math.sin(pose.yaw))
        )
    r = command.v / command.omega
    a = pose.yaw + command.omega * t
    return np.column_stack(
        (pose.x + r * (np.sin(a) - math.sin(pose.yaw)), pose.y - r * (np.cos(a) - math.cos(pose.yaw)))
    )

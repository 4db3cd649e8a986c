"""When a drive has arrived, apart from the controller that drives it (as Nav2 keeps them), and
the turn on the spot that lines the robot up with the goal's heading once it is there."""

from __future__ import annotations

import math
from dataclasses import dataclass

from tnapf_sim.types import Pose2D, Twist2D, wrap_angle


@dataclass(frozen=True)
class GoalChecker:
    """Arrival: within ``xy_goal_tolerance`` of the goal (and ``yaw_goal_tolerance`` of its heading
    when ``check_yaw``). Nav2's SimpleGoalChecker defaults are 0.25 m / 0.25 rad; the paper's
    figures need better, so the xy default here is 0.01 m.

    ``stateful`` is Nav2's parameter of that name, with its default: once the position is within
    tolerance, the navigator keeps it as reached while the robot turns to the goal's heading, until
    the path changes. Without it, a turn on the spot that moves the estimate by a centimetre (the
    scan matcher's correction, the wheels' slip) throws the robot back to driving towards a goal
    it is on, and at a 1 cm tolerance it can dither there for seconds."""

    xy_goal_tolerance: float = 0.01
    yaw_goal_tolerance: float = 0.25
    check_yaw: bool = True
    stateful: bool = True

    def position_reached(self, pose: Pose2D, goal: Pose2D) -> bool:
        return math.hypot(goal.x - pose.x, goal.y - pose.y) <= self.xy_goal_tolerance

    def heading_reached(self, pose: Pose2D, goal: Pose2D) -> bool:
        return not self.check_yaw or abs(wrap_angle(goal.yaw - pose.yaw)) <= self.yaw_goal_tolerance

    def reached(self, pose: Pose2D, goal: Pose2D) -> bool:
        return self.position_reached(pose, goal) and self.heading_reached(pose, goal)


@dataclass(frozen=True)
class RotateToGoal:
    """At the goal's position, turn on the spot towards its heading: a proportional turn rate,
    capped (rad/s per rad, rad/s)."""

    gain: float = 2.0
    max_rate: float = 1.0

    def compute_command(self, pose: Pose2D, goal: Pose2D) -> Twist2D:
        rate = self.gain * wrap_angle(goal.yaw - pose.yaw)
        return Twist2D(0.0, max(-self.max_rate, min(self.max_rate, rate)))

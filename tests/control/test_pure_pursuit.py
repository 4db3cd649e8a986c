import math

import numpy as np
import pytest

from tnapf_sim.control.collision_monitor import CollisionMonitorConfig, must_stop
from tnapf_sim.control.goal_checker import GoalChecker, RotateToGoal
from tnapf_sim.control.pure_pursuit import PurePursuitConfig, RegulatedPurePursuit
from tnapf_sim.types import Pose2D, Scan, Twist2D


def follow(path, pose, steps=2000, dt=0.05, goal_tol=0.02):
    """Integrate a unicycle under the controller; returns the poses visited."""
    ctrl = RegulatedPurePursuit(dt=dt)
    ctrl.set_path(np.array(path, float))
    checker = GoalChecker(xy_goal_tolerance=goal_tol, check_yaw=False)
    goal = Pose2D(*path[-1])
    poses = [pose]
    for _ in range(steps):
        if checker.reached(pose, goal):
            break
        cmd = ctrl.compute_command(pose, Twist2D())
        yaw = pose.yaw + cmd.omega * dt
        pose = Pose2D(pose.x + cmd.v * dt * math.cos(yaw), pose.y + cmd.v * dt * math.sin(yaw), yaw)
        poses.append(pose)
    return poses


def test_follows_a_straight_line_and_stops_within_tolerance():
    poses = follow([(0, 0), (3, 0)], Pose2D(0, 0.1, 0.0))
    end = poses[-1]
    assert math.hypot(end.x - 3, end.y) <= 0.02
    assert max(abs(p.y) for p in poses[len(poses) // 2 :]) < 0.01  # converged onto the line
    assert len(poses) < 2000


def test_rotates_to_heading_first_when_facing_away():
    ctrl = RegulatedPurePursuit()
    ctrl.set_path(np.array([(0, 0), (2, 0)], float))
    cmd = ctrl.compute_command(Pose2D(0, 0, math.pi), Twist2D())
    assert cmd.v == 0.0 and cmd.omega != 0.0
    assert abs(cmd.omega) <= PurePursuitConfig().max_angular_accel * 0.05 + 1e-9  # ramped


def test_slows_on_approach_and_on_tight_curves():
    cfg = PurePursuitConfig()
    ctrl = RegulatedPurePursuit(cfg)
    ctrl.set_path(np.array([(0, 0), (5, 0)], float))
    far = ctrl.compute_command(Pose2D(0, 0, 0), Twist2D()).v
    near = ctrl.compute_command(Pose2D(4.9, 0, 0), Twist2D()).v
    assert far == pytest.approx(cfg.desired_linear_vel) and near < far
    assert near >= cfg.min_approach_linear_velocity
    ctrl.set_path(np.array([(0, 0), (0.1, 0), (0.1, 2.0)], float))
    curved = ctrl.compute_command(Pose2D(0, 0, 0.5), Twist2D())
    assert curved.v < cfg.desired_linear_vel


def test_turns_a_corner_without_going_back():
    poses = follow([(0, 0), (2, 0), (2, 2)], Pose2D(0, 0, 0))
    end = poses[-1]
    assert math.hypot(end.x - 2, end.y - 2) <= 0.02
    xs = [p.x for p in poses]
    assert max(xs) < 2.1  # the corner is cut inwards, not overshot


def test_collision_monitor_stops_only_for_returns_in_the_way():
    cfg = CollisionMonitorConfig()
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)

    def scan_with(point_angle, distance):
        ranges = np.full(360, np.inf)
        near = np.abs(angles - point_angle) < math.radians(3)
        ranges[near] = distance
        return Scan(0.0, angles, ranges, np.isfinite(ranges), 0.15, 12.0)

    ahead = scan_with(0.0, 0.2)
    assert must_stop(ahead, Twist2D(0.2, 0.0), cfg)
    assert not must_stop(ahead, Twist2D(-0.2, 0.0), cfg)  # backing away from it
    assert not must_stop(ahead, Twist2D(0.0, 1.0), cfg)  # turning on the spot
    beside = scan_with(math.pi / 2, 0.2)
    assert not must_stop(beside, Twist2D(0.2, 0.0), cfg)
    assert not must_stop(scan_with(0.0, 0.4), Twist2D(0.2, 0.0), cfg)


def test_rotate_to_goal_turns_the_short_way_and_is_capped():
    rotate = RotateToGoal()
    at = Pose2D(1.0, 1.0, 0.0)
    assert rotate.compute_command(at, Pose2D(1.0, 1.0, 0.2)).omega == pytest.approx(0.4)
    assert rotate.compute_command(at, Pose2D(1.0, 1.0, -3.0)).omega == -1.0
    assert rotate.compute_command(Pose2D(1.0, 1.0, 3.0), Pose2D(1.0, 1.0, -3.0)).omega > 0  # across +-pi
    assert rotate.compute_command(at, Pose2D(1.0, 1.0, 0.2)).v == 0.0

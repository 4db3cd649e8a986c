import math

import pytest

from tnapf_sim.control import VelocityLimits, limit_twist, wheel_speeds
from tnapf_sim.control.operator import WaypointOperator
from tnapf_sim.types import Pose2D, Twist2D

LIMITS = VelocityLimits()
B = 0.23


def test_top_speeds_are_clamped_after_ramping_up():
    cmd = Twist2D(5.0, 0.0)
    state = Twist2D()
    for _ in range(200):
        state = limit_twist(cmd, state, 0.05, LIMITS, B)
    assert state.v == pytest.approx(0.7)


def test_acceleration_and_deceleration_limits():
    up = limit_twist(Twist2D(0.5, 0.0), Twist2D(), 0.1, LIMITS, B)
    assert up.v == pytest.approx(0.03)  # 0.3 m/s^2 for 0.1 s
    down = limit_twist(Twist2D(0.0, 0.0), Twist2D(0.5, 0.0), 0.1, LIMITS, B)
    assert down.v == pytest.approx(0.5 - 0.036)  # decel 0.36 m/s^2
    spin = limit_twist(Twist2D(0.0, 2.0), Twist2D(), 0.1, LIMITS, B)
    assert spin.omega == pytest.approx(0.35)
    # reversing direction brakes first, at the deceleration limit
    rev = limit_twist(Twist2D(-0.5, 0.0), Twist2D(0.01, 0.0), 0.1, LIMITS, B)
    assert rev.v == pytest.approx(0.01 - 0.036)


def test_outer_wheel_limit_keeps_curvature():
    out = limit_twist(Twist2D(0.7, 1.0), Twist2D(), 10.0, LIMITS, B)  # long dt: ramp completes
    left, right = wheel_speeds(out, 0.035, B)
    assert max(abs(left), abs(right)) * 0.035 <= 0.7 + 1e-3
    assert out.omega / out.v == pytest.approx(1.0 / 0.7, rel=1e-3)


def test_non_finite_command_is_refused():
    with pytest.raises(ValueError, match="finite"):
        limit_twist(Twist2D(math.nan, 0.0), Twist2D(), 0.1, LIMITS, B)
    with pytest.raises(ValueError, match="max_linear"):
        VelocityLimits(max_linear=-1)


def test_wheel_speeds_of_pure_rotation_are_opposite():
    left, right = wheel_speeds(Twist2D(0.0, 1.0), 0.035, B)
    assert left == pytest.approx(-right) and right == pytest.approx(0.115 / 0.035)


def test_operator_turns_in_place_then_drives_and_stops():
    op = WaypointOperator([(1.0, 0.0), (1.0, 1.0)])
    assert op.compute_command(Pose2D(0.0, 0.0, math.pi)).v == 0.0  # facing away: turn first
    cmd = op.compute_command(Pose2D(0.0, 0.0, 0.0))
    assert cmd.v > 0 and abs(cmd.omega) < 1e-9
    op.compute_command(Pose2D(0.95, 0.0, math.pi / 2))  # within pass radius of the first waypoint
    assert op.index == 1
    assert op.compute_command(Pose2D(1.0, 0.99, math.pi / 2)) == Twist2D()
    assert op.done

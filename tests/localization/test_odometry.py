import math

import pytest

from tnapf_sim.localization import WheelOdometry
from tnapf_sim.types import Pose2D

R, B, TPR = 0.035, 0.23, 2578.33


def ticks(metres: float) -> int:
    return round(metres / (2 * math.pi * R) * TPR)


def test_straight_line():
    odo = WheelOdometry(R, B, TPR, Pose2D(1.0, 2.0, math.pi / 2))
    pose = odo.update(ticks(2.0), ticks(2.0))
    assert pose.x == pytest.approx(1.0, abs=1e-9)
    assert pose.y == pytest.approx(2.0 + 2.0, abs=1e-4)
    assert odo.distance == pytest.approx(2.0, abs=1e-4)


def test_arc_integration_is_exact_whatever_the_update_rate():
    # a quarter circle of radius 1 m: wheels roll (1 -+ B/2) * pi/2
    left, right = (1 - B / 2) * math.pi / 2, (1 + B / 2) * math.pi / 2
    coarse = WheelOdometry(R, B, TPR)
    one = coarse.update(ticks(left), ticks(right))
    fine = WheelOdometry(R, B, TPR)
    for k in range(1, 101):
        many = fine.update(ticks(left * k / 100), ticks(right * k / 100))
    for pose in (one, many):
        assert pose.x == pytest.approx(1.0, abs=2e-4)
        assert pose.y == pytest.approx(1.0, abs=2e-4)
        assert pose.yaw == pytest.approx(math.pi / 2, abs=1e-3)


def test_spin_in_place_wraps_heading():
    odo = WheelOdometry(R, B, TPR)
    arc = B / 2 * 2 * math.pi
    pose = odo.update(-ticks(arc), ticks(arc))
    assert abs(pose.x) < 1e-9 and abs(pose.y) < 1e-9
    assert abs(pose.yaw) < 1e-3


def test_bad_geometry_is_refused():
    with pytest.raises(ValueError, match="wheel_radius"):
        WheelOdometry(0.0, B, TPR)

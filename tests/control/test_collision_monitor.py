"""The collision monitor takes the robot's size from its caller (the robot's footprint)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tnapf_sim.control.collision_monitor import CollisionMonitorConfig, must_stop, slow_down, zone_radius
from tnapf_sim.sim.config import RobotConfig
from tnapf_sim.types import Footprint, Scan, Twist2D

ANGLES = -math.pi + 2 * math.pi * np.arange(360) / 360


def wall_ahead(distance: float) -> Scan:
    r = np.full(360, np.inf)
    beams = slice(170, 191)
    r[beams] = distance / np.cos(ANGLES[beams])
    return Scan(0.0, ANGLES, r, np.isfinite(r), 0.15, 12.0)


def test_the_footprint_given_decides_the_zones_and_the_old_field_still_works():
    config = CollisionMonitorConfig()
    forward = Twist2D(0.3, 0.0)
    scan = wall_ahead(0.25)  # beyond the Kobuki's stop zone (0.176 + 0.05), inside a 0.3 m robot's
    assert not must_stop(scan, forward, config)
    assert not must_stop(scan, forward, config, RobotConfig().footprint)
    assert must_stop(scan, forward, config, Footprint(robot_radius=0.3))
    assert must_stop(scan, forward, config, 0.3)
    assert must_stop(scan, forward, CollisionMonitorConfig(robot_radius=0.3))  # the old way
    assert not must_stop(scan, Twist2D(-0.3, 0.0), config, 0.3)  # the wall is behind a reverse


def test_slow_down_follows_the_footprint_and_a_polygon_uses_its_circumscribed_radius():
    config = CollisionMonitorConfig()
    scan = wall_ahead(0.85)  # beyond 0.176 + 0.6, inside 0.3 + 0.6
    fast = Twist2D(0.5, 0.2)
    assert slow_down(scan, fast, config) == fast
    slowed = slow_down(scan, fast, config, Footprint(robot_radius=0.3))
    assert slowed.v == pytest.approx(0.15) and slowed.omega == pytest.approx(0.06)
    square = Footprint(footprint=[(0.2, 0.2), (-0.2, 0.2), (-0.2, -0.2), (0.2, -0.2)])
    assert zone_radius(config, square) == pytest.approx(0.2 * math.sqrt(2))
    assert zone_radius(config) == 0.176
    with pytest.raises(ValueError, match="radius must be a positive number"):
        zone_radius(config, -1.0)

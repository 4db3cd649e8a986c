"""The robot footprint (Nav2's robot_radius / footprint / footprint_padding): radii worked by hand."""

from __future__ import annotations

import math

import pytest

from tnapf_sim.config_tree import build
from tnapf_sim.defaults import FOOTPRINT_PADDING, INFLATION_RADIUS, KOBUKI_RADIUS
from tnapf_sim.errors import ConfigError
from tnapf_sim.grid.costmap_config import CostmapConfig
from tnapf_sim.sim.config import RobotConfig
from tnapf_sim.types import Footprint

SQUARE = ((0.2, 0.2), (-0.2, 0.2), (-0.2, -0.2), (0.2, -0.2))


def test_a_circles_radii_are_its_radius_plus_the_padding():
    disc = Footprint(robot_radius=0.176, footprint_padding=0.074)
    assert disc.is_circle and disc.inscribed_radius == 0.25 and disc.circumscribed_radius == 0.25
    assert Footprint(robot_radius=0.3).inscribed_radius == 0.3


def test_a_squares_radii_worked_by_hand():
    # a 0.4 m square padded by 0.05 m along x and y is a 0.5 m square: half side 0.25 to its
    # edges, half diagonal 0.25 sqrt 2 to its corners
    square = Footprint(footprint=SQUARE, footprint_padding=0.05)
    assert square.padded_points()[0] == pytest.approx((0.25, 0.25))
    assert square.inscribed_radius == pytest.approx(0.25)
    assert square.circumscribed_radius == pytest.approx(0.25 * math.sqrt(2))
    # off-centre rectangle x in [-0.1, 0.3], y in [-0.2, 0.2]: nearest edge the back one, 0.1 m;
    # farthest corner (0.3, 0.2), sqrt(0.13)
    rect = Footprint(footprint=[(0.3, 0.2), (-0.1, 0.2), (-0.1, -0.2), (0.3, -0.2)])
    assert rect.inscribed_radius == pytest.approx(0.1)
    assert rect.circumscribed_radius == pytest.approx(math.sqrt(0.13))
    # triangle (0.4, 0), (-0.2, 0.4), (-0.2, -0.4): its back edge x = -0.2 is 0.2 m away, nearer
    # than its front edges (0.16 / sqrt 0.52 = 0.222) and than any vertex; farthest the back
    # corners, sqrt(0.2)
    tri = Footprint(footprint=[(0.4, 0.0), (-0.2, 0.4), (-0.2, -0.4)])
    assert tri.inscribed_radius == pytest.approx(0.2)
    assert tri.circumscribed_radius == pytest.approx(math.sqrt(0.2))


def test_the_robots_footprint_and_the_default_padding_keep_the_inscribed_radius_at_0_25():
    body = RobotConfig().footprint
    assert body == Footprint(robot_radius=KOBUKI_RADIUS) and body.footprint_padding == 0.0
    padded = CostmapConfig().padded(body)
    assert padded.footprint_padding == FOOTPRINT_PADDING
    assert padded.inscribed_radius == INFLATION_RADIUS == 0.25  # exactly: every figure stays the same
    assert RobotConfig(base_radius=0.2).footprint.robot_radius == 0.2


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "give either robot_radius or footprint"),
        ({"robot_radius": 0.2, "footprint": SQUARE}, "give either robot_radius or footprint"),
        ({"robot_radius": -0.1}, "robot_radius must be a positive number of metres, got -0.1"),
        ({"robot_radius": True}, "robot_radius must be a positive number"),
        (
            {"robot_radius": 0.2, "footprint_padding": float("inf")},
            "footprint_padding must be a number of metres",
        ),
        ({"robot_radius": 0.2, "footprint_padding": -0.2}, "footprint_padding -0.2 m leaves nothing"),
        ({"footprint": [(0.1, 0.1), (0.2, 0.2)]}, "footprint must list at least three finite"),
        ({"footprint": [(0.1, 0.1, 0.0)]}, "footprint must be a list of \\(x, y\\) points"),
        ({"footprint": [(0.1, 0.1), (0.3, 0.1), (0.3, 0.3)]}, "footprint must enclose the robot's centre"),
    ],
)
def test_bad_footprints_are_one_line_errors_naming_the_key(kwargs, message):
    with pytest.raises(ValueError, match=message) as err:  # a ConfigError once read from a file
        Footprint(**kwargs)
    assert "\n" not in str(err.value)


def test_a_footprint_reads_from_plain_data():
    fp = build(Footprint, {"footprint": [[0.2, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.2, -0.2]]}, "robot")
    assert fp.footprint == SQUARE and fp.with_padding(0.05).inscribed_radius == pytest.approx(0.25)
    with pytest.raises(ConfigError, match=r"^robot: robot_radius must be a positive number"):
        build(Footprint, {"robot_radius": 0}, "robot")

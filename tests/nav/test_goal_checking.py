"""At the goal's position the navigator turns the robot to the goal's heading. A stateful goal
checker (Nav2's default) holds the position as reached during that turn, so an estimate nudged a
centimetre off by the turn does not send the robot driving again; a new path lets go of it."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from tnapf_sim.control.goal_checker import GoalChecker
from tnapf_sim.errors import PluginError
from tnapf_sim.grid.costmap_2d import Costmap2D
from tnapf_sim.grid.occupancy import FREE, OccupancyGrid
from tnapf_sim.nav import controllers
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.nav.navigator import Navigator
from tnapf_sim.nav.outcome import DriveStatus
from tnapf_sim.sim import SimConfig
from tnapf_sim.types import Pose2D, Twist2D

GOAL = Pose2D(1.5, 1.0, 0.0)
FACING_AWAY = math.pi / 2  # a quarter turn from the goal's heading: more than the 0.25 rad tolerance


def navigator(stateful: bool) -> Navigator:
    grid = OccupancyGrid(np.full((40, 40), FREE, dtype=np.uint8), resolution=0.05)
    footprint = SimConfig().robot.footprint
    config = NavConfig(goal=GoalChecker(stateful=stateful))
    costmap = Costmap2D(grid, footprint, config.costmap)
    # an open floor: every point is far from the map's (absent) walls
    localizer = SimpleNamespace(
        lost=False, rejected_in_a_row=0, grid=grid, distance_to_map=lambda xs, ys: np.full(np.shape(xs), 9.0)
    )
    waypoints = np.array([[0.5, 1.0], [1.0, 1.0], [GOAL.x, GOAL.y]])
    nav = Navigator(GOAL, costmap, waypoints, config, localizer, lambda pose: None, 20, 0.18)
    # a fresh scan that sees nothing, so the monitor lets the robot drive
    nav.last_scan = SimpleNamespace(time=0.0, points=lambda: np.zeros((0, 2)))
    return nav


def command(nav: Navigator, x: float, yaw: float) -> Twist2D | None:
    return nav._decide(Pose2D(x, GOAL.y, yaw), Twist2D(), 0.0)


@pytest.mark.parametrize("stateful", [True, False])
def test_on_the_goal_the_robot_turns_on_the_spot(stateful):
    nav = navigator(stateful)
    turn = command(nav, GOAL.x, FACING_AWAY)
    assert turn.v == 0.0 and turn.omega < 0.0  # towards heading 0, the short way
    assert command(nav, GOAL.x, 0.1) is None and nav.status is DriveStatus.REACHED


def test_a_stateful_checker_keeps_turning_when_the_estimate_slips_off_the_goal():
    nav = navigator(stateful=True)
    command(nav, GOAL.x, FACING_AWAY)
    slipped = command(nav, GOAL.x - 0.03, FACING_AWAY)  # 3 cm off: outside the 1 cm tolerance
    assert slipped.v == 0.0 and slipped.omega < 0.0
    assert command(nav, GOAL.x - 0.03, 0.1) is None and nav.status is DriveStatus.REACHED


def test_a_checker_without_state_drives_again_when_the_estimate_slips_off():
    nav = navigator(stateful=False)
    command(nav, GOAL.x, FACING_AWAY)
    assert command(nav, GOAL.x - 0.03, 0.1) is not None  # not reached: the position counts again
    assert nav.status is not DriveStatus.REACHED


def test_a_new_path_lets_go_of_the_reached_position():
    nav = navigator(stateful=True)
    command(nav, GOAL.x, FACING_AWAY)
    nav._set_path(np.array([[1.0, 1.0], [GOAL.x, GOAL.y]]))
    assert command(nav, GOAL.x - 0.3, 0.0) is not None and nav.status is not DriveStatus.REACHED


class PlainChecker:
    """A plugin's checker as the protocol had it before ``stateful``: asked for both every step."""

    def __init__(self, config):
        self.inner = GoalChecker(stateful=False)

    def position_reached(self, pose, goal):
        return self.inner.position_reached(pose, goal)

    def reached(self, pose, goal):
        return self.inner.reached(pose, goal)


class StatefulWithoutHeading(PlainChecker):
    stateful = True


def plugin(monkeypatch, factory) -> None:
    monkeypatch.setattr(controllers.GOAL_CHECKERS, "get", lambda name: factory)


def test_a_plugin_checker_without_the_stateful_attribute_is_asked_every_step(monkeypatch):
    plugin(monkeypatch, PlainChecker)
    nav = navigator(stateful=True)  # the config's own checker is not the one used
    assert isinstance(nav.goal_checker, PlainChecker)
    command(nav, GOAL.x, FACING_AWAY)
    assert command(nav, GOAL.x - 0.03, 0.1) is not None and nav.status is not DriveStatus.REACHED


def test_a_stateful_plugin_checker_without_heading_reached_is_refused_when_made(monkeypatch):
    plugin(monkeypatch, StatefulWithoutHeading)
    with pytest.raises(PluginError, match=r"has no heading_reached\(\)"):
        navigator(stateful=True)

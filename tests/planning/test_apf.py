"""The classic potential field: the paper's three failure modes (its Figure 6) on small maps of our
own, each ended with its typed reason; and on 10,000 generated maps it always stops, never walks an
illegal step, and never claims a path where none exists."""

from __future__ import annotations

import numpy as np
import pytest

from tests.planning.helpers import reachable, uniform_problems
from tnapf_sim.planning import PlanStatus, plan
from tnapf_sim.planning.validate import path_problem

FAILURES = {PlanStatus.LOCAL_MINIMUM, PlanStatus.TRAPPED, PlanStatus.GOAL_UNREACHABLE_NEAR_OBSTACLE}


def test_a_wall_on_the_line_to_the_goal_is_a_local_minimum():
    blocked = np.zeros((21, 21), bool)
    blocked[6:15, 12] = True
    r = plan(blocked, (10, 1), (10, 19), planner="apf")
    assert r.status == PlanStatus.LOCAL_MINIMUM and not r.success
    assert r.details["stalled_at"] == (10, 10)  # in front of the wall, on the line
    # a path exists: the failure is the method's, and A* finds the way round
    assert plan(blocked, (10, 1), (10, 19), planner="astar").success


def test_a_pocket_among_three_obstacles_is_a_trap():
    blocked = np.zeros((21, 21), bool)
    blocked[6:8, 9:14] = True
    blocked[13:15, 9:14] = True
    blocked[9:12, 15:17] = True
    r = plan(blocked, (10, 1), (10, 19), planner="apf")
    assert r.status == PlanStatus.TRAPPED and r.details["stalled_at"] == (10, 13)
    assert "trap" in r.reason


def test_a_goal_beside_an_obstacle_cannot_be_reached():
    blocked = np.zeros((21, 21), bool)
    blocked[8:13, 16:19] = True
    r = plan(blocked, (10, 1), (10, 15), planner="apf")
    assert r.status == PlanStatus.GOAL_UNREACHABLE_NEAR_OBSTACLE
    assert r.details["stalled_at"] == (10, 14)  # a cell short of the goal
    # weaker repulsion lets the robot in
    assert plan(blocked, (10, 1), (10, 15), planner="apf", k_rep=1.0).success


def test_in_free_space_it_walks_straight_to_the_goal():
    r = plan(np.zeros((30, 30), bool), (2, 3), (25, 21), planner="apf")
    assert r.success and r.status == PlanStatus.OK
    assert r.length_cells == pytest.approx(plan(np.zeros((30, 30), bool), (2, 3), (25, 21), planner="astar",
                                                heuristic="octile").length_cells)  # fmt: skip


def test_on_generated_maps_it_always_stops_with_a_legal_walk_or_a_typed_failure():
    outcomes = {s: 0 for s in (PlanStatus.OK, *FAILURES)}
    for i, blocked, start, goal, _ in uniform_problems(31, 10_000, 31, 0.4, crowded="skip"):
        r = plan(blocked, start, goal, planner="apf")
        outcomes[r.status] += 1
        walked = r.details["walked"]
        assert tuple(walked[0]) == start
        # never a step against the corner rule, and the potential falls at every step
        assert path_problem(blocked, walked, start, tuple(walked[-1])) is None, i
        field = r.details["potential"]
        assert (np.diff(field[walked[:, 0], walked[:, 1]]) < 0).all(), i
        if r.success:
            assert reachable(blocked, start, goal, "forbid") and tuple(walked[-1]) == goal
        else:
            assert r.status in FAILURES and r.reason
    # the method's weakness in numbers: on random clutter most descents stall
    assert outcomes == {
        PlanStatus.OK: 1671,
        PlanStatus.TRAPPED: 4837,
        PlanStatus.GOAL_UNREACHABLE_NEAR_OBSTACLE: 2496,
        PlanStatus.LOCAL_MINIMUM: 995,
    }

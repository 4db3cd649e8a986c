"""Jump point search on 10,000 generated maps, each under a drawn corner rule: a path exactly when
scipy's labelling says one exists, every step a legal move, and the length of scipy's Dijkstra
optimum; and the same work counts on every call."""

from __future__ import annotations

import numpy as np
import pytest

from tests.planning.helpers import optimum, reachable, uniform_problems
from tnapf_sim.planning import PlanStatus, plan
from tnapf_sim.planning.validate import path_problem

MAPS = 10_000


def problems():
    return uniform_problems(29, MAPS, 33, 0.45)


def test_jps_is_optimal_and_legal_under_every_corner_rule():
    found = 0
    for i, blocked, start, goal, policy in problems():
        r = plan(blocked, start, goal, planner="jps", corner_cutting=policy)
        exists = reachable(blocked, start, goal, policy)
        assert r.success == exists, (i, policy)
        if not exists:
            assert r.status == PlanStatus.NO_PATH
            continue
        found += 1
        assert r.length_cells == pytest.approx(optimum(blocked, start, goal, policy), abs=1e-9), (i, policy)
        assert path_problem(blocked, r.path, start, goal, policy) is None, (i, policy)
    assert found > 8000


def test_jps_expands_fewer_nodes_than_astar_on_an_open_map():
    blocked = np.zeros((200, 200), bool)
    blocked[50:150, 100] = True
    jp = plan(blocked, (0, 0), (199, 199), planner="jps")
    a = plan(blocked, (0, 0), (199, 199), planner="astar", heuristic="octile")
    assert jp.length_cells == pytest.approx(a.length_cells)
    assert jp.nodes_expanded * 10 < a.nodes_expanded
    again = plan(blocked, (0, 0), (199, 199), planner="jps")
    assert (again.nodes_expanded, again.nodes_searched) == (jp.nodes_expanded, jp.nodes_searched)


def test_start_equal_to_goal_and_the_bound():
    blocked = np.zeros((6, 6), bool)
    same = plan(blocked, (3, 3), (3, 3), planner="jps")
    assert same.success and same.length_cells == 0 and same.path.tolist() == [[3, 3]]
    blocked[:, 3] = True
    blocked[0, 3] = False
    bounded = plan(blocked, (5, 0), (5, 5), planner="jps", max_expansions=1)
    assert bounded.status == PlanStatus.ITERATION_BOUND

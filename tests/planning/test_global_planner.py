"""global_planner against potentials computed by hand from ROS's formulas, and its quirks."""

import math

import numpy as np
import pytest

from tnapf_sim.grid.costmap import CostGrid
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.planning import PlanStatus, plan


def quadratic(ta, tc, cost):
    """QuadraticCalculator's update from the two lower neighbour potentials, in float32."""
    ta, tc, hf = np.float32(ta), np.float32(tc), np.float32(cost)
    lo, dc = min(ta, tc), np.float32(abs(tc - ta))
    if dc >= hf:
        return np.float32(lo + hf)
    d = np.float32(dc / hf)
    return np.float32(lo + hf * np.float32(-0.2301 * d * d + 0.5307 * d + 0.7040))


def test_astar_expander_potentials_on_a_free_grid_by_hand():
    # Start (3,3), goal (3,6). Expansion order: the start, then (3,4) (priority 50 + 2 x 50), then
    # (3,5) (100 + 1 x 50), then the goal. A cell with one known neighbour gets that + 50; (4,4)
    # sees (4,3) and (3,4) at 50 each: the quadratic's two-neighbour update, 50 + 50 x 0.7040;
    # (4,5) sees (4,4) at 85.2 and (3,5) at 100.
    r = plan(np.zeros((7, 7), bool), (3, 3), (3, 6), planner="global_planner")
    pot = r.details["potential_field"]
    expected = {
        (3, 3): 0.0,
        (3, 4): 50.0,
        (3, 2): 50.0,
        (4, 3): 50.0,
        (2, 3): 50.0,
        (4, 4): quadratic(50, 50, 50),
        (2, 4): quadratic(50, 50, 50),
        (3, 5): 100.0,
        (4, 5): quadratic(100, 85.2, 50),
        (3, 6): 150.0,
    }
    for cell, value in expected.items():
        assert pot[cell] == pytest.approx(float(value), abs=1e-4), cell
    assert float(quadratic(50, 50, 50)) == pytest.approx(85.2, abs=1e-4)
    assert float(quadratic(100, 85.2, 50)) == pytest.approx(127.2463, abs=1e-3)
    assert (r.nodes_expanded, r.nodes_paper) == (3, 12)
    # gradient descent from the goal down this field is the straight row, in half-cell steps
    assert r.polyline.tolist() == [[3, 3], [3, 3.5], [3, 4], [3, 4.5], [3, 5], [3, 6]]
    assert r.length_cells == 3.0 and r.straight_steps is None


def test_simple_potential_and_grid_path_count_manhattan_steps():
    # Without the quadratic, a cell's potential is its parent's plus cost + neutral cost, so on a
    # free grid it is 50 x the 4-connected distance along the expansion tree.
    r = plan(
        np.zeros((7, 9), bool), (1, 1), (5, 7), planner="global_planner", potential="simple", path="grid"
    )
    pot = r.details["potential_field"]
    assert pot[5, 7] == 50 * (4 + 6)
    assert r.success and tuple(r.path[0]) == (1, 1) and tuple(r.path[-1]) == (5, 7)
    steps = np.abs(np.diff(r.polyline, axis=0)).max(axis=1)
    assert (steps == 1).all()  # grid path: whole-cell moves to one of eight neighbours


def corridor_with_cost(cost):
    costs = np.full((3, 7), 254, np.uint8)
    costs[1, :] = 0
    costs[1, 3] = cost
    grid = OccupancyGrid.from_blocked(costs >= 253, resolution=0.1)
    return CostGrid(costs, grid)


def test_cost_plus_neutral_wraps_as_the_unsigned_char_it_is_passed_as():
    # AStarExpansion passes costs[n] + neutral_cost to an unsigned char parameter: 200 + 50 = 250
    # is kept, 220 + 50 = 270 wraps to 14, so the costlier cell is the cheaper one to cross.
    p200 = plan(corridor_with_cost(200), (1, 1), (1, 5), planner="global_planner")
    p220 = plan(corridor_with_cost(220), (1, 1), (1, 5), planner="global_planner")
    assert p200.details["potential_field"][1, 3] == 50 + 250
    assert p220.details["potential_field"][1, 3] == 50 + 14
    assert p220.details["potential_field"][1, 5] < p200.details["potential_field"][1, 5]


def test_inscribed_and_lethal_cells_are_not_entered_but_the_goals_surroundings_get_potentials():
    costs = np.zeros((7, 9), np.uint8)
    costs[2:5, 3] = 253  # inscribed: at or above lethal_cost 253, never entered by the expander
    costs[4, 7] = 254  # lethal, next to the goal
    grid = CostGrid(costs, OccupancyGrid.from_blocked(costs >= 253, resolution=0.1))
    r = plan(grid, (3, 1), (3, 7), planner="global_planner")
    assert r.success
    pot = r.details["potential_field"]
    assert np.isinf(pot[2:5, 3]).all() and not r.search_counts[2:5, 3].any()
    # clearEndpoint gives every cell within two of the goal a potential, the lethal one too
    assert np.isfinite(pot[4, 7])
    assert r.length_cells >= 6.0 and not r.monotone


def test_no_path_and_unreachable_goal_are_typed_failures():
    blocked = np.zeros((6, 6), bool)
    blocked[:, 3] = True
    for expander in ("astar", "dijkstra"):
        r = plan(blocked, (1, 1), (4, 5), planner="global_planner", expander=expander)
        assert not r.success and r.status == PlanStatus.NO_PATH and r.details["failed_stage"] == "potential"
        assert math.isinf(r.length_m)

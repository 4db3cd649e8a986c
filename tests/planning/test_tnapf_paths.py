"""Paths a robot would drive: no out-and-back spur on any shipped world, and the concave trap
the paper says TNAPF avoids, on hand-drawn maps and on the u_trap world."""

import numpy as np
import pytest

from tests.planning.helpers import TNAPF_LEGACY_OPTIONS, worst_spur
from tnapf_sim.grid.costmap import make_cost_grid
from tnapf_sim.planning import plan
from tnapf_sim.world import load_world, rasterize, resolve_world
from tnapf_sim.world.spec import available_worlds


def world_problem(name):
    world = load_world(resolve_world(name))
    grid = make_cost_grid(rasterize(world, resolution=0.05))
    start = grid.grid.world_to_cell(world.start.x, world.start.y)
    goal = grid.grid.world_to_cell(world.goal.x, world.goal.y)
    return grid, start, goal


def test_worst_spur_measures_what_it_says():
    assert worst_spur([(0, 0), (0, 1), (0, 2), (0, 3)]) == 1
    assert worst_spur([(0, 0), (0, 1), (0, 2), (1, 2), (1, 1), (1, 0)]) == 5  # out and back


@pytest.mark.parametrize("name", available_worlds())
def test_tnapf_paths_on_shipped_worlds_have_no_spur(name):
    grid, start, goal = world_problem(name)
    r = plan(grid, start, goal, planner="tnapf")
    assert r.success
    assert worst_spur(r.path) <= 3
    optimum = plan(grid, start, goal, planner="astar", heuristic="octile")
    assert r.length_cells <= 1.2 * optimum.length_cells


def test_the_walks_loops_cut_only_at_revisits_leave_long_detours_in_the_office():
    # why loops are cut where the walk comes back next to a cell, not only onto one: the chain
    # sweeps the office's rooms row by row, and no sweep steps on a cell twice
    grid, start, goal = world_problem("office")
    cut = plan(grid, start, goal, planner="tnapf")
    uncut = plan(grid, start, goal, planner="tnapf", loops="revisits")
    assert worst_spur(uncut.path) > 3 and uncut.length_cells > 2 * cut.length_cells


def draw(rows):
    return np.array([[ch == "#" for ch in row] for row in reversed(rows)], dtype=bool)


U_MAP = draw(
    [
        "..................",
        "..................",
        "......#######.....",
        "............#.....",
        "............#.....",
        "S...........#....G",
        "............#.....",
        "............#.....",
        "......#######.....",
        "..................",
        "..................",
    ]
)


def inside_the_u(shape):
    mask = np.zeros(shape, bool)
    mask[3:8, 6:12] = True  # the pocket: rows between the arms, columns from the mouth to the back
    return mask


def test_tnapf_does_not_enter_a_concave_trap_on_the_line_to_the_goal():
    start, goal = (5, 0), (5, 17)
    r = plan(U_MAP, start, goal, planner="tnapf")
    assert r.success and r.details["rectangles_filled"] >= 1
    pocket = inside_the_u(U_MAP.shape)
    assert not pocket[r.path[:, 0], r.path[:, 1]].any()
    assert not (r.search_counts[pocket] > 0).any()  # not even searched: the rectangle closed it
    # without the rectangles (the paper's eq. 7-8), the walk runs into the pocket first
    bare = plan(U_MAP, start, goal, planner="tnapf", rectangles=False)
    assert bare.success and (bare.search_counts[pocket] > 0).any()
    assert worst_spur(r.path) <= 3


def test_the_u_trap_world_is_gone_round_not_into():
    grid, start, goal = world_problem("u_trap")
    world = load_world(resolve_world("u_trap"))
    u = next(o for o in world.obstacles if o.name == "u_shape")
    xs = [v[0] for v in u.vertices]
    ys = [v[1] for v in u.vertices]
    # the pocket's cells: between the arms (y 1.3 - 2.7) and from the mouth (x 1.8) to the back
    centres = grid.grid.cells_to_world(np.argwhere(np.ones(grid.shape, bool)))
    pocket = (
        (centres[:, 0] > min(xs)) & (centres[:, 0] < 2.9) & (centres[:, 1] > 1.3) & (centres[:, 1] < 2.7)
    ).reshape(grid.shape)
    assert max(ys) - min(ys) > 1.5 and pocket.sum() > 100
    r = plan(grid, start, goal, planner="tnapf")
    assert r.success and not pocket[r.path[:, 0], r.path[:, 1]].any()
    assert not (r.search_counts[pocket] > 0).any()
    # Regions grown only in a 7 x 7 window (the earlier interpretation) never see the whole U, so
    # no rectangle closes it: the walk goes into the pocket and back out.
    legacy = plan(grid, start, goal, planner="tnapf", **TNAPF_LEGACY_OPTIONS)
    assert legacy.success and pocket[legacy.path[:, 0], legacy.path[:, 1]].any()
    assert legacy.length_cells > 1.2 * r.length_cells

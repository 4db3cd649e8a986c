import numpy as np
import pytest

from tnapf_sim import OccupancyGrid, available_planners, plan
from tnapf_sim.errors import (
    GridError,
    OccupiedCellError,
    OutOfBoundsError,
    PlanningError,
    UnknownOptionError,
    UnknownPlannerError,
)
from tnapf_sim.grid import UNKNOWN
from tnapf_sim.planning import PlanStatus, planner_options


def test_registry_lists_the_planners():
    assert {"astar", "dijkstra", "tnapf", "global_planner"} <= set(available_planners())
    assert planner_options("astar")["heuristic"] == "manhattan"
    # the paper's reading by default: whole regions, the Figure 5 chain, every area on the line
    tn = planner_options("tnapf")
    assert (tn["region_radius"], tn["local_search"], tn["line"], tn["heuristic"]) == (
        None,
        "chain",
        "supercover",
        "manhattan",
    )
    gp = planner_options("global_planner")
    assert (gp["expander"], gp["potential"], gp["path"]) == ("astar", "quadratic", "gradient")
    assert (gp["lethal_cost"], gp["neutral_cost"], gp["cost_factor"]) == (253, 50, 3.0)


def test_occupancy_grid_resolution_scales_length_and_unknown_blocks():
    cells = np.zeros((5, 5), np.uint8)
    g = OccupancyGrid(cells, resolution=0.1)
    r = plan(g, (0, 0), (0, 4))
    assert r.length_m == pytest.approx(0.4) and r.length_cells == pytest.approx(4)
    cells = cells.copy()
    cells[:, 2] = UNKNOWN
    assert not plan(OccupancyGrid(cells), (0, 0), (0, 4)).success


def test_manhattan_astar_is_not_optimal_but_octile_is():
    # Manhattan overestimates diagonal moves, so A* with it may return a longer path.
    rng = np.random.default_rng(3)
    worse = 0
    for _ in range(200):
        b = rng.random((15, 15)) < 0.3
        b[0, 0] = b[14, 14] = False
        m = plan(b, (0, 0), (14, 14), heuristic="manhattan")
        o = plan(b, (0, 0), (14, 14), heuristic="octile")
        if m.success:
            worse += m.length_cells > o.length_cells + 1e-9
    assert worse > 0


@pytest.mark.parametrize(
    "grid, start, goal, kwargs, exc, match",
    [
        (np.zeros((3, 3)), (0, 0), (5, 0), {}, OutOfBoundsError, r"goal cell \(5, 0\) is outside"),
        (np.zeros((3, 3)), (-1, 0), (2, 2), {}, OutOfBoundsError, "start"),
        (np.eye(3), (0, 0), (2, 1), {}, OccupiedCellError, r"start cell \(0, 0\) is occupied"),
        (np.zeros((0, 3)), (0, 0), (0, 1), {}, GridError, "non-empty 2-D"),
        (np.zeros((2, 2, 2)), (0, 0), (0, 1), {}, GridError, "non-empty 2-D"),
        (np.array([["a"]]), (0, 0), (0, 0), {}, GridError, "boolean or numeric"),
        (np.zeros((3, 3)), (0.5, 0), (2, 2), {}, PlanningError, "pair of integers"),
        (np.zeros((3, 3)), (0, 0), (2, 2), {"planner": "astr"}, UnknownPlannerError, "did you mean 'astar'"),
        (
            np.zeros((3, 3)),
            (0, 0),
            (2, 2),
            {"heuristc": "octile"},
            UnknownOptionError,
            "did you mean 'heuristic'",
        ),
        (
            np.zeros((3, 3)),
            (0, 0),
            (2, 2),
            {"heuristic": "octil"},
            UnknownOptionError,
            "did you mean 'octile'",
        ),
        (
            np.zeros((3, 3)),
            (0, 0),
            (2, 2),
            {"planner": "tnapf", "region_radius": -1},
            UnknownOptionError,
            "non-negative",
        ),
        (
            np.zeros((3, 3)),
            (0, 0),
            (2, 2),
            {"planner": "dijkstra", "heuristic": "octile"},
            UnknownOptionError,
            "no option",
        ),
    ],
)
def test_bad_input_is_a_clear_error(grid, start, goal, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        plan(grid, start, goal, **kwargs)


def test_same_input_same_output():
    rng = np.random.default_rng(11)
    b = rng.random((40, 40)) < 0.3
    b[0, 0] = b[39, 39] = False
    for name in ("astar", "tnapf"):
        a, c = plan(b, (0, 0), (39, 39), planner=name), plan(b, (0, 0), (39, 39), planner=name)
        assert (a.path == c.path).all() and a.nodes_searched == c.nodes_searched
        assert (a.search_counts == c.search_counts).all()


@pytest.mark.parametrize("planner", ["astar", "dijkstra", "tnapf"])
def test_search_time_is_part_of_the_call_time(planner):
    # The search is timed inside the call, so it is positive and never more than the whole call.
    r = plan(np.zeros((8, 8), bool), (0, 0), (7, 7), planner=planner)
    assert 0.0 < r.search_time_s <= r.time_s


def test_command_line_options_parse_to_typed_values():
    from tnapf_sim.planning import parse_option, resolve_options

    parsed = dict(
        parse_option(t)
        for t in (
            "heuristic=octile",
            "region_radius=4",
            "local_search=open_list",
            "rectangles=false",
            "max_iterations=none",
        )
    )
    assert parsed == {
        "heuristic": "octile",
        "region_radius": 4,
        "local_search": "open_list",
        "rectangles": False,
        "max_iterations": None,
    }
    assert resolve_options("tnapf", parsed)["region_radius"] == 4
    assert parse_option("cost_factor=2.5") == ("cost_factor", 2.5)
    for bad in ("heuristic", "=3", "line="):
        with pytest.raises(ValueError, match="NAME=VALUE"):
            parse_option(bad)


@pytest.mark.parametrize("name", sorted(available_planners()))
def test_every_planner_refuses_bad_endpoints_and_handles_start_equal_to_goal(name):
    grid = np.zeros((6, 7), bool)
    grid[2, 3] = True
    with pytest.raises(OutOfBoundsError):
        plan(grid, (0, 0), (6, 0), planner=name)
    with pytest.raises(OccupiedCellError):
        plan(grid, (2, 3), (0, 0), planner=name)
    with pytest.raises(OccupiedCellError):
        plan(grid, (0, 0), (2, 3), planner=name)
    same = plan(grid, (4, 5), (4, 5), planner=name)
    assert same.success and same.length_cells == 0 and same.status == PlanStatus.OK
    assert same.points().tolist()[0] == [4.0, 5.0]


def test_a_boolean_grid_is_planned_on_without_a_copy_and_left_as_it_was():
    import numpy as np

    from tnapf_sim.planning import available_planners, plan

    grid = np.zeros((12, 12), dtype=bool)
    grid[3:9, 6] = True
    before = grid.copy()
    for name in available_planners():
        r = plan(grid, (5, 1), (5, 10), planner=name)
        assert r.success or name == "apf", name
        if r.success and r.polyline is None:  # the compiled step count agrees with the path
            steps = np.abs(np.diff(r.path, axis=0)).sum(axis=1)
            assert (r.straight_steps, r.diagonal_steps) == (int((steps == 1).sum()), int((steps == 2).sum()))
    assert np.array_equal(grid, before)

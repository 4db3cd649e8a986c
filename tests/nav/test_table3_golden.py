"""The headless regression of the paper's Table 3: the corridor pipeline against a golden file.

The golden file is regenerated on purpose only, with ``python scripts/regen_golden.py`` (see its
docstring). Everything the run decides is deterministic for a seed and compared exactly (counts,
flags, reasons) or to 1e-6 relative (floats that depend on floating-point paths, in case another
CPU rounds differently); wall-clock figures are not compared at all.

The run compared is ``tnapf-sim run --world corridor`` (seed 0, every default; also recorded and
logged, which must change nothing), run once for the suite (``corridor_run_dir`` in
tests/conftest.py) and read back from what it writes: metrics.json and the map it built.
"""

import dataclasses
import json
import math
from collections.abc import Mapping

import numpy as np
import pytest

from tests.conftest import ROOT, call
from tests.nav.golden import GOLDEN, compare
from tests.planning.helpers import worst_spur
from tnapf_sim.cli.run import main as run_main
from tnapf_sim.experiments.navigation import run_world
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.grid.costmap import make_costmap
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.planning import plan
from tnapf_sim.planning.validate import path_problem
from tnapf_sim.sim import SimConfig
from tnapf_sim.types import Pose2D
from tnapf_sim.world import load_world, resolve_world


class _View(Mapping):
    """A metrics.json object read as the metrics it was written from: its keys also attributes."""

    def __init__(self, data: dict) -> None:
        self._data = data

    def __getitem__(self, key):
        value = self._data[key]
        return _View(value) if isinstance(value, dict) else value

    def __iter__(self):
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


class CorridorRun:
    """The corridor run, from its outputs: ``table`` (metrics.json without the configuration it
    repeats), ``metrics`` (the same, keys as attributes), the map it built (``grid``) and the cost
    grid planned on, made again from the map with the figures metrics.json records of it."""

    def __init__(self, folder) -> None:
        from tnapf_sim.grid.costmap import make_cost_grid
        from tnapf_sim.grid.rosmap import load_map

        data = json.loads((folder / "metrics.json").read_text())
        assert data.pop("config")["world"] == "corridor"
        self.table = data
        self.metrics = _View(data)
        self.grid = load_map(folder / "map.yaml")
        c = data["costmap"]
        if "inscribed_radius_m" in c:  # Nav2's names: inscribed, and inflation (where costs end)
            inscribed, inflation = c["inscribed_radius_m"], c["inflation_radius_m"]
        else:
            inscribed, inflation = c["inflation_radius_m"], c["cost_inflation_radius_m"]
        self.cost_grid = make_cost_grid(
            self.grid,
            c["resolution"],
            inscribed_radius=inscribed,
            inflation_radius=inflation,
            cost_scaling_factor=c["cost_scaling_factor"],
            unknown_is_blocked=c["unknown_is_blocked"],
        )
        assert list(self.cost_grid.grid.shape) == c["shape"]
        self.costmap = self.cost_grid.grid


@pytest.fixture(scope="module")
def corridor_run(corridor_run_dir):
    return CorridorRun(corridor_run_dir / "run")


def test_corridor_metrics_match_the_golden_file(corridor_run):
    expected = json.loads(GOLDEN.read_text())
    assert expected == without_wall_clock(expected)  # the golden file holds no machine-speed figure
    actual = without_wall_clock(json.loads(json.dumps(corridor_run.table)))
    compare(actual, expected)


def test_every_planned_path_is_legal_and_no_shorter_than_the_optimum(corridor_run):
    # independent of the golden file: the paths themselves, checked against the cost grid
    world = load_world(resolve_world("corridor"))
    cg = corridor_run.cost_grid
    blocked = cg.grid.blocked()
    start = cg.grid.world_to_cell(world.start.x, world.start.y)
    goal = cg.grid.world_to_cell(world.goal.x, world.goal.y)
    optimum = plan(cg, start, goal, planner="astar", heuristic="octile").length_m * 100
    for name, entry in corridor_run.metrics.planners.items():
        r = plan(cg, start, goal, planner=name, **entry.options)
        assert r.length_m * 100 == pytest.approx(entry.path_length_cm, rel=1e-12), name
        if r.polyline is None:  # grid paths: legal moves, and the octile A* is optimal
            assert path_problem(blocked, r.path, start, goal) is None, name
            assert entry.path_length_cm >= optimum - 1e-9, name
        else:  # global_planner's polyline is any-angle: never below the straight line
            assert entry.path_length_cm >= 100 * cg.resolution * math.dist(start, goal), name


def test_corridor_floors(corridor_run):
    planners = corridor_run.metrics.planners
    assert list(planners) == ["global_planner", "tnapf", "astar"]
    assert planners["astar"].options == {"heuristic": "octile"}
    for name in planners:
        d = planners[name].drive
        assert d.reached_goal and d.collisions == 0, name
        assert d.final_position_error_m <= 0.05, name
        assert d.mean_localization_error_m <= 0.05, name
    # the paper's direction of effect on nodes holds, in its own count and in distinct cells
    assert planners["tnapf"].nodes_paper < planners["global_planner"].nodes_paper
    assert planners["tnapf"].nodes_searched < planners["global_planner"].nodes_searched


def test_paper_direction_of_effect_on_path_length(corridor_run):
    # Table 3: the paper's planner is shorter than global_planner's A* (3.999 % there). On the
    # built corridor map it is too (4.9 % on seed 0), and within 1 % of the 8-neighbour optimum.
    planners = corridor_run.metrics.planners
    tnapf, baseline = planners["tnapf"].path_length_cm, planners["global_planner"].path_length_cm
    assert tnapf < baseline
    assert corridor_run.table["optimization_pct"]["length"] > 0
    assert tnapf <= 1.01 * planners["astar"].path_length_cm


def test_the_cost_grid_blocks_what_the_binary_planning_grid_blocks(corridor_run):
    # TNAPF and A* run on the cost grid with lethal and inscribed cells blocked: exactly the map
    # inflated by the inscribed radius, so their figures are those of the binary planning grid.
    costmap = NavConfig().costmap
    inscribed = costmap.padded(SimConfig().robot.footprint).inscribed_radius
    assert inscribed == pytest.approx(0.25)
    binary = make_costmap(corridor_run.grid, costmap.resolution, inscribed, costmap.unknown_is_blocked)
    assert (corridor_run.cost_grid.grid.blocked() == binary.blocked()).all()
    costs = corridor_run.cost_grid.costs
    assert set(np.unique(costs)) - set(range(0, 253)) <= {253, 254}
    assert (costs > 0).sum() > binary.blocked().sum()  # inflation costs reach beyond the blocked cells


def test_global_planners_plan_never_crosses_a_blocked_cell(corridor_run):
    world = load_world(resolve_world("corridor"))
    cg = corridor_run.cost_grid
    start = cg.grid.world_to_cell(world.start.x, world.start.y)
    goal = cg.grid.world_to_cell(world.goal.x, world.goal.y)
    r = plan(cg, start, goal, planner="global_planner")
    pts = r.polyline
    # sample every segment densely; every sample lies in a cell below the inscribed cost
    t = np.linspace(0.0, 1.0, 21)[:, None, None]
    samples = (pts[:-1] + t * (pts[1:] - pts[:-1])).reshape(-1, 2)
    cells = np.rint(samples).astype(int)
    assert (cg.costs[cells[:, 0], cells[:, 1]] < 253).all()
    straight = np.hypot(*np.subtract(goal, start))
    assert r.length_cells >= straight
    entry = corridor_run.metrics.planners["global_planner"]
    assert math.isclose(entry.path_length_cm, r.length_m * 100, rel_tol=1e-12)
    assert entry.straight_steps is None and entry.nodes_paper == 4 * r.nodes_expanded


def test_tnapfs_paths_on_built_maps_have_no_out_and_back_spur(corridor_run):
    world = load_world(resolve_world("corridor"))
    cg = corridor_run.cost_grid
    start = cg.grid.world_to_cell(world.start.x, world.start.y)
    goal = cg.grid.world_to_cell(world.goal.x, world.goal.y)
    r = plan(cg, start, goal, planner="tnapf")
    assert worst_spur(r.path) <= 3
    assert r.length_m * 100 == corridor_run.metrics.planners["tnapf"].path_length_cm


def test_the_papers_8_neighbour_astar_is_already_optimal_on_the_built_map(corridor_run):
    # Why TNAPF can at best tie an 8-neighbour A* here: on this grid the Manhattan A* path (the
    # paper's Table 1 baseline) is as short as the octile (optimal) one.
    world = load_world(resolve_world("corridor"))
    costmap = corridor_run.costmap
    start = costmap.world_to_cell(world.start.x, world.start.y)
    goal = costmap.world_to_cell(world.goal.x, world.goal.y)
    manhattan = plan(costmap, start, goal, planner="astar", heuristic="manhattan")
    optimum_cm = corridor_run.metrics.planners["astar"].path_length_cm
    assert math.isclose(manhattan.length_m * 100, optimum_cm, rel_tol=1e-9)


def test_unreachable_goal_is_a_reported_failure_not_a_hang(corridor_run):
    world = load_world(resolve_world("corridor"))
    inside_rooms = dataclasses.replace(world, goal=Pose2D(2.8, 2.3, 0.0))  # free, but in a closed room
    run = run_world(inside_rooms, seed=0, grid=corridor_run.grid, map_source="built map")
    for entry in run.metrics.planners.values():
        assert entry.success is False and entry.drive is None
        assert "goal" in entry.reason  # the goal cell is unknown on the map, so blocked


def test_goal_inside_an_obstacle_or_a_map_that_does_not_fit_end_with_one_line(tmp_path, corridor_run, capsys):
    bad_world = tmp_path / "w.yaml"
    text = (
        (ROOT / "worlds" / "corridor.yaml")
        .read_text()
        .replace("goal: {x: 4.6, y: 4.95", "goal: {x: 0.55, y: 3.2")
    )
    bad_world.write_text(text)
    out = tmp_path / "out"
    done = call(run_main, ["--world", bad_world, "--out", out], capsys)
    assert done.returncode == 2 and "goal (0.55, 3.2) lies inside obstacles[0] (pillar)" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and not out.exists()
    # a 2 m x 2 m crop of the corridor's map does not reach its start
    from tnapf_sim.grid.rosmap import save_map

    small = corridor_run.grid.with_cells(corridor_run.grid.cells[:40, :40])
    save_map(small, tmp_path / "small.yaml")
    done = call(run_main, ["--map", tmp_path / "small.yaml", "--out", out], capsys)
    assert done.returncode == 2 and "the map does not cover the world's start (1, 1.05)" in done.stderr
    assert not out.exists()


def test_an_obstacle_missing_from_the_map_stops_the_robot_and_it_replans_round(corridor_run):
    """A box the map does not know blocks the right corridor: the collision monitor stops the robot,
    the recovery backs off, adds what the lidar saw to the planning grid and replans round the
    rooms; no collision, and the goal is still reached."""
    from tnapf_sim.world.spec import Box

    world = load_world(resolve_world("corridor"))
    blocked_world = dataclasses.replace(
        world,
        obstacles=(*world.obstacles, Box((4.55, 1.9), (0.9, 0.3), height=0.6, name="trolley")),
        pieces=(),
    )
    # The Manhattan A* plans through the right corridor, where the trolley stands.
    run = run_world(
        blocked_world,
        ("astar",),
        seed=0,
        grid=corridor_run.grid,
        map_source="built map",
        planner_options={"astar": {"heuristic": "manhattan"}},
    )
    d = run.metrics.planners["astar"].drive
    assert d.collisions == 0
    assert d.recoveries >= 1 and d.replans >= 1
    assert d.reached_goal, d.reason


def test_a_replan_whose_goal_is_covered_by_what_the_robot_saw_ends_as_none(corridor_run):
    """When the obstacles a recovery adds cover the goal cell, the replan reports no path (the
    drive then ends as goal_unreachable) instead of raising the planner's OccupiedCellError."""
    from tnapf_sim.grid.costmap import LETHAL_OBSTACLE, CostGrid
    from tnapf_sim.grid.occupancy import OccupancyGrid
    from tnapf_sim.nav.drive import DriveRequest, _replan

    world = load_world(resolve_world("corridor"))
    costmap = corridor_run.costmap
    blocked = costmap.blocked().copy()
    goal_cell = costmap.world_to_cell(world.goal.x, world.goal.y)
    blocked[goal_cell] = True

    def seen(mask):  # the drive's costmap with what the robot saw lethal
        costs = np.where(mask, LETHAL_OBSTACLE, corridor_run.cost_grid.costs).astype(np.uint8)
        return CostGrid(costs, OccupancyGrid.from_blocked(mask, costmap.resolution, costmap.origin))

    for name in ("astar", "global_planner"):
        request = DriveRequest(world, corridor_run.grid, np.zeros((0, 2)), name)
        assert _replan(request, world.start, seen(blocked)) is None, name
    blocked[goal_cell] = False
    assert (
        _replan(DriveRequest(world, corridor_run.grid, np.zeros((0, 2)), "astar"), world.start, seen(blocked))
        is not None
    )


def test_planner_options_reach_the_plan_and_the_record(corridor_run):
    world = load_world(resolve_world("corridor"))
    run = run_world(
        world,
        ("tnapf",),
        seed=0,
        grid=corridor_run.grid,
        map_source="built map",
        planner_options={"tnapf": {"heuristic": "octile"}},
    )
    entry = run.metrics.planners["tnapf"]
    assert entry.options == {"heuristic": "octile"}
    start = run.costmap.world_to_cell(world.start.x, world.start.y)
    goal = run.costmap.world_to_cell(world.goal.x, world.goal.y)
    direct = plan(run.costmap, start, goal, planner="tnapf", heuristic="octile")
    assert entry.nodes_searched == direct.nodes_searched
    assert entry.path_length_cm == direct.length_m * 100
    assert entry.drive.reached_goal and entry.drive.collisions == 0
    assert corridor_run.metrics.planners["tnapf"].options == {}


@pytest.mark.parametrize(
    "option, message",
    [
        ("tnapf.heuristik=octile", "did you mean 'heuristic'"),
        ("dijkstra.corner_cutting=allow", "not run"),
        ("heuristic=octile", "PLANNER.NAME=VALUE"),
    ],
)
def test_a_bad_planner_option_is_one_line_before_any_mapping(tmp_path, option, message, capsys):
    out = tmp_path / "out"
    proc = call(run_main, ["--planner-option", option, "--out", out], capsys)
    assert proc.returncode == 2 and message in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].count(message) == 1
    assert not out.exists()

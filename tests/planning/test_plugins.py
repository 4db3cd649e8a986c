"""The GlobalPlanner protocol, create_planner, and planners from other packages' entry points
(``tnapf_sim.planners``), tested with fake entry points instead of installed packages."""

import importlib.metadata
from types import SimpleNamespace

import numpy as np
import pytest

from tnapf_sim.errors import PluginError, UnknownOptionError, UnknownPlannerError
from tnapf_sim.grid.costmap import CostGrid
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.planning import GlobalPlanner, available_planners, create_planner, make_problem, plan, registry
from tnapf_sim.planning.options import Option, positive_int
from tnapf_sim.planning.results import PlanResult


class ToyPlanner:
    """Toy: a straight row then a straight column (for the tests)."""

    options = {"detour": Option(0, positive_int, "unused")}

    def __init__(self, detour=0):
        self.detour = detour

    def plan(self, costmap, start, goal) -> PlanResult:
        problem = make_problem(costmap, start, goal)
        (r0, c0), (r1, c1) = problem.start, problem.goal
        cols = range(c0, c1 + 1) if c1 >= c0 else range(c0, c1 - 1, -1)
        rows = range(r0, r1 + 1) if r1 >= r0 else range(r0, r1 - 1, -1)
        path = np.array([(r0, c) for c in cols] + [(r, c1) for r in list(rows)[1:]], np.int64)
        n = float(len(path) - 1)
        return PlanResult(True, path, n * problem.resolution, n, len(path), len(path), 0.0, "toy")


def _register_toy_fn():
    registry.register_planner_class("toy_fn", ToyPlanner, summary="toy, from a registration function")


class FakeEntryPoint(SimpleNamespace):
    def load(self):
        return self.target() if callable(self.target) and self.name == "broken" else self.target


@pytest.fixture
def fake_plugins(monkeypatch):
    def broken():
        raise ImportError("No module named 'toy_missing'")

    dist = SimpleNamespace(name="toy-dist")
    eps = [
        FakeEntryPoint(name="toy", value="toy_pkg:ToyPlanner", dist=dist, target=ToyPlanner),
        FakeEntryPoint(name="toy_fn", value="toy_pkg:register", dist=dist, target=_register_toy_fn),
        FakeEntryPoint(name="broken", value="toy_missing:Planner", dist=dist, target=broken),
        FakeEntryPoint(name="not_a_planner", value="toy_pkg:NUMBER", dist=dist, target=42),
    ]
    calls = []
    real = importlib.metadata.entry_points

    def entry_points(**kw):
        if kw.get("group") != "tnapf_sim.planners":
            return real(**kw)  # numba looks up its own extensions the same way
        calls.append(kw)
        return eps

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))  # loaded plugins are undone
    return calls


def test_a_plugin_class_is_found_by_name_lazily_and_plans(fake_plugins):
    grid = np.zeros((4, 5), bool)
    assert plan(grid, (0, 0), (3, 3), planner="astar").success
    assert fake_plugins == []  # built-ins never look for plugins
    assert "toy" in available_planners() and "toy" not in registry._REGISTRY
    r = plan(grid, (0, 0), (3, 4), planner="toy")
    assert r.success and r.planner == "toy" and r.length_cells == 7.0
    assert r.path.tolist()[0] == [0, 0] and r.path.tolist()[-1] == [3, 4]
    assert isinstance(create_planner("toy", detour=2), ToyPlanner)
    assert available_planners()["toy"] == "Toy: a straight row then a straight column (for the tests)."


def test_a_registration_function_plugin_registers_its_planner(fake_plugins):
    assert plan(np.zeros((3, 3), bool), (2, 2), (0, 0), planner="toy_fn").length_cells == 4.0
    assert registry.planner_spec("toy_fn").summary == "toy, from a registration function"


def test_plugin_options_are_checked_when_the_planner_is_created(fake_plugins):
    with pytest.raises(UnknownOptionError, match="did you mean 'detour'"):
        create_planner("toy", detuor=1)
    with pytest.raises(UnknownOptionError, match="option 'detour': expected a positive integer"):
        create_planner("toy", detour=-1)


def test_an_unknown_name_still_suggests_one_among_builtins_and_plugins(fake_plugins):
    with pytest.raises(UnknownPlannerError, match="did you mean 'astar'"):
        plan(np.zeros((3, 3), bool), (0, 0), (2, 2), planner="astra")
    with pytest.raises(UnknownPlannerError, match="did you mean 'toy'") as info:
        create_planner("toyy")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("name", "words"),
    [
        ("broken", ["'broken'", "toy_missing:Planner", "toy-dist", "failed to load", "toy_missing"]),
        ("not_a_planner", ["'not_a_planner'", "toy_pkg:NUMBER", "toy-dist", "neither a GlobalPlanner"]),
    ],
)
def test_a_broken_entry_point_is_a_plugin_error_naming_it_and_its_distribution(fake_plugins, name, words):
    with pytest.raises(PluginError) as info:
        create_planner(name)
    assert all(w in str(info.value) for w in words), str(info.value)
    assert "\n" not in str(info.value)


def test_builtin_planners_are_global_planners_configured_once():
    planner = create_planner("astar", heuristic="octile")
    assert isinstance(planner, GlobalPlanner)
    grid = np.zeros((6, 6), bool)
    grid[1:5, 3] = True
    a = planner.plan(grid, (0, 0), (5, 5))
    b = plan(grid, (0, 0), (5, 5), planner="astar", heuristic="octile")
    assert a.path.tolist() == b.path.tolist() and a.length_cells == b.length_cells
    counts = [(r.nodes_searched, r.nodes_expanded, r.nodes_paper) for r in (a, b)]
    assert counts[0] == counts[1]
    with pytest.raises(UnknownOptionError, match="did you mean 'heuristic'"):
        create_planner("astar", heuristc="octile")


class LayeredCostmap:
    """Stands in for a layered costmap: all it offers a planner is cost_grid()."""

    def __init__(self, cost_grid):
        self._cost_grid = cost_grid

    def cost_grid(self):
        return self._cost_grid


@pytest.mark.parametrize("name", ["astar", "global_planner", "tnapf"])
def test_an_object_with_a_cost_grid_method_plans_as_its_cost_grid(name):
    blocked = np.zeros((8, 8), bool)
    blocked[2:6, 4] = True
    costs = np.where(blocked, 254, 0).astype(np.uint8)
    costs[1, 1:4] = 100  # inflation a cost-aware planner goes round
    grid = OccupancyGrid(np.where(blocked, 100, 0).astype(np.uint8), resolution=0.1)
    cost_grid = CostGrid(costs, grid)
    direct = plan(cost_grid, (0, 0), (7, 7), planner=name)
    layered = plan(LayeredCostmap(cost_grid), (0, 0), (7, 7), planner=name)
    assert direct.path.tolist() == layered.path.tolist() and direct.length_m == layered.length_m

"""Every registered global planner on generated worlds whose seeds are drawn afresh each run (printed,
and fixed with TNAPF_WORLD_SEEDS=barn:S,rooms:S,clutter:S to repeat a failure): it reaches the
goal through free cells, no shorter than the straight line, and the optimal A* is as long as an
independent shortest path (scipy's Dijkstra on the same cells). The worlds' names are in the
test ids, so a failure names its world."""

import hashlib
import math
import os

import numpy as np
import pytest

from tnapf_sim.grid.costmap import make_cost_grid
from tnapf_sim.planning import available_planners, plan
from tnapf_sim.world import rasterize
from tnapf_sim.world.difficulty import shortest_path
from tnapf_sim.world.generate import generate, parse_name


def drawn_names() -> list[str]:
    fixed = os.environ.get("TNAPF_WORLD_SEEDS")
    if fixed:
        return [str(parse_name(n)) for n in fixed.split(",")]
    # xdist's workers collect apart and must agree: they share the run's id, a fresh one per run
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    entropy = int(hashlib.sha256(run.encode()).hexdigest()[:16], 16) if run else None
    seeds = np.random.default_rng(entropy).integers(0, 10_000, size=3)
    return [f"{family}:{seed}" for family, seed in zip(("barn", "rooms", "clutter"), seeds, strict=True)]


#: Planners that are not complete and may stop short by design: the attraction-repulsion field
#: descends to a local minimum of its potential wherever obstacles make one.
INCOMPLETE = {"apf"}
NAMES = drawn_names()
print(f"\ngenerated worlds for the planner checks (repeat with TNAPF_WORLD_SEEDS={','.join(NAMES)})")


@pytest.fixture(scope="module")
def problems():
    out = {}
    for name in NAMES:
        world = generate(name).world
        costs = make_cost_grid(rasterize(world, resolution=0.05))
        start = costs.grid.world_to_cell(world.start.x, world.start.y)
        goal = costs.grid.world_to_cell(world.goal.x, world.goal.y)
        out[name] = (costs, start, goal)
    return out


@pytest.mark.parametrize("name", NAMES)
def test_every_planner_reaches_the_goal_through_free_cells(problems, name):
    costs, start, goal = problems[name]
    blocked = costs.grid.blocked()
    for planner in sorted(set(available_planners()) - INCOMPLETE):
        r = plan(costs, start, goal, planner=planner)
        assert r.success, (name, planner, r.status, r.reason)
        assert tuple(r.path[0]) == start, (name, planner)
        end = goal
        if planner == "navfn" and r.details["potential_field"][goal] >= 1e10:
            # NavFn's sweep bound, max(cells / 20, width + height), may stop the wave before it
            # reaches the goal; the path then ends at the reached point nearest to it within
            # `tolerance` (0.5 m), as Nav2's does (docs/planners.md): barn:7707 ended 1 cell short
            # (drawn before BARN's start and goal were moved off the walls)
            assert r.details["cycles"] == r.details["cycle_bound"], (name, planner)
            assert math.dist(r.path[-1], goal) * costs.grid.resolution <= 0.5 + 1e-9, (name, planner)
            end = tuple(r.path[-1])
        assert tuple(r.path[-1]) == end, (name, planner)
        cells = np.asarray(r.path)
        assert not blocked[cells[:, 0], cells[:, 1]].any(), (name, planner)
        assert r.length_cells >= math.dist(start, end) - 1e-9, (name, planner)


@pytest.mark.parametrize("name", NAMES)
def test_optimal_astar_matches_an_independent_shortest_path(problems, name):
    costs, start, goal = problems[name]
    reference = shortest_path(costs.grid.blocked(), start, goal)
    length = sum(math.dist(a, b) for a, b in zip(reference, reference[1:], strict=False))
    r = plan(costs, start, goal, planner="astar", heuristic="octile")
    assert r.length_cells == pytest.approx(length, rel=1e-9), name

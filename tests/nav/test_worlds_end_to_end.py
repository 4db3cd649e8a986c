"""Every shipped world besides the corridor (whose run is pinned by the golden file) mapped,
planned and driven end to end by the three Table 3 planners."""

from __future__ import annotations

import pytest

from tests.planning.helpers import worst_spur
from tnapf_sim.experiments.navigation import run_world
from tnapf_sim.planning import plan
from tnapf_sim.world import load_world, resolve_world


@pytest.mark.parametrize("name, seed", [("office", 1), ("maze", 0), ("warehouse", 0)])
def test_a_world_runs_end_to_end(name, seed):
    world = load_world(resolve_world(name))
    run = run_world(world, seed=seed)
    start = run.costmap.world_to_cell(world.start.x, world.start.y)
    goal = run.costmap.world_to_cell(world.goal.x, world.goal.y)
    assert worst_spur(plan(run.cost_grid, start, goal, planner="tnapf").path) <= 3
    for planner, entry in run.metrics.planners.items():
        assert entry.success, planner
        d = entry.drive
        assert d.reached_goal and d.collisions == 0, planner
        assert d.final_position_error_m <= 0.05, planner

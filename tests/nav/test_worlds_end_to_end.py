"""Every shipped world besides the corridor (whose run is pinned by the golden file), and two
generated worlds of different families drawn afresh each run, mapped, planned and driven end to
end by the three Table 3 planners, each stopping within the localisation floor."""

from __future__ import annotations

import hashlib
import os

import numpy as np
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


FAMILIES = ("barn", "rooms", "clutter")


def drawn_worlds(count: int = 2) -> list[str]:
    """Generated worlds drawn afresh each test run, of ``count`` different families (their names
    are printed and in the test ids; TNAPF_DRIVE_WORLD=NAME[,NAME] repeats them), so the drive is
    not only proven on worlds it was tuned on."""
    fixed = os.environ.get("TNAPF_DRIVE_WORLD")
    if fixed:
        return [name.strip() for name in fixed.split(",") if name.strip()]
    # xdist's workers collect apart and must agree: they share the run's id, a fresh one per run
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    entropy = int(hashlib.sha256(run.encode()).hexdigest()[:16], 16) if run else None
    rng = np.random.default_rng(entropy)
    families = rng.permutation(len(FAMILIES))[:count]
    return [f"{FAMILIES[f]}:{int(rng.integers(0, 10_000))}" for f in families]


#: What the mapping drive of a freshly drawn world may end off by: above the worst of the 700
#: measured, which was 8.9 cm (rooms). What the mapping aims at is far tighter and not met
#: (docs/mapping.md); this guards the end-to-end run against a map gone wrong.
MAP_ERROR_BOUND_M = 0.15

DRAWN = drawn_worlds()
print(
    f"\ngenerated worlds for the end-to-end drive: {', '.join(DRAWN)} "
    f"(repeat with TNAPF_DRIVE_WORLD={','.join(DRAWN)})"
)


@pytest.mark.slow
@pytest.mark.parametrize("name", DRAWN)
def test_a_generated_world_runs_end_to_end(name):
    world = load_world(resolve_world(name))
    run = run_world(world, seed=0)
    # the filter's error at its last update, within 0.5 m of the goal: about what the map is off
    # by there. Over 700 fresh generated worlds (seed 0) 2.3-2.7 cm at the median per family and
    # 8.9 cm at worst (rooms); rooms:1991 9.1 cm (docs/worlds.md, scripts/mapping_accuracy.py)
    map_error = run.mapping.quality["final_error_m"]
    assert map_error <= MAP_ERROR_BOUND_M, (name, map_error)
    for planner, entry in run.metrics.planners.items():
        assert entry.success, (name, planner)
        d = entry.drive
        assert d.reached_goal and d.collisions == 0, (name, planner, d.status)
        # the drive stops where its map puts the goal, within the shipped worlds' 5 cm; what
        # the map itself is off by there comes on top
        final = d.final_position_error_m
        assert final <= map_error + 0.05, (name, planner, final, map_error)
        assert d.mean_localization_error_m <= 0.10, (name, planner, d.mean_localization_error_m)

"""Drives that meet faults: what the robot does about each one, and that every run ends with a
typed outcome. The map is the corridor's ground truth, so that no mapping run is needed."""

from __future__ import annotations

import json

import pytest

from tnapf_sim.config_tree import build
from tnapf_sim.experiments.navigation import run_world
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.grid.costmap_config import CostmapConfig
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.sim.faults import FaultsConfig
from tnapf_sim.world import load_world, rasterize, resolve_world

PLANNERS = ("global_planner", "tnapf", "astar")
BOTH_DOORS = [{"at_s": 1.0, "close": "door_west"}, {"at_s": 1.0, "close": "door_south"}]


@pytest.fixture(scope="module")
def corridor():
    world = load_world(resolve_world("corridor"))
    return world, rasterize(world, 0.05)


def drives(corridor, fault_data, planners=PLANNERS, seed=0, config=None):
    world, grid = corridor
    run = run_world(
        world, planners, seed=seed, grid=grid, map_source="truth",
        config=config or NavConfig(planning_repeats=1), faults=build(FaultsConfig, fault_data, "faults"),
    )  # fmt: skip
    return run, {name: run.metrics.planners[name].drive for name in planners}


@pytest.mark.parametrize("seed", [0, 1])
def test_a_box_dropped_on_the_path_is_seen_and_driven_round(corridor, seed):
    run, outcome = drives(
        corridor, {"events": [{"at_s": 2.0, "add_box": {"on_path": 0.5, "size": [0.4, 0.4]}}]}, seed=seed
    )
    for name, d in outcome.items():
        assert d.reached_goal and d.collisions == 0, (name, d.reason)
        assert d.replans >= 1, name  # it did not reach the goal by luck: the path was changed
        assert d.fault_events[0][1].startswith("box box[0] appears")


def test_with_both_doors_closed_every_drive_ends_goal_unreachable_within_60_s(corridor):
    _, outcome = drives(corridor, {"events": BOTH_DOORS})
    for name, d in outcome.items():
        assert d.status.value == "goal_unreachable" and d.collisions == 0, name
        assert d.end_time_s < 60.0, (name, d.end_time_s)
        assert d.recoveries == NavConfig().behaviors.number_of_retries == sum(d.recovery_counts.values())
        assert all(d.recovery_counts[k] >= 1 for k in ("clear_costmap", "spin", "wait", "back_up"))


def test_with_one_door_closed_the_robot_goes_the_other_way_round(corridor):
    _, open_ring = drives(corridor, {}, planners=("astar",))
    taken = open_ring["astar"].trajectory
    # close the door the undisturbed drive passes through
    west = (taken[:, 1] > 2.0).any() and (taken[:, 0] < 1.65).any() and taken[0, 1] < 2.0
    door = "door_west" if west and (taken[taken[:, 1] > 2.0][:, 0] < 1.65).any() else "door_south"
    _, outcome = drives(corridor, {"events": [{"at_s": 1.0, "close": door}]})
    for name, d in outcome.items():
        assert d.reached_goal and d.collisions == 0, (name, d.reason)
    other = outcome["astar"].trajectory
    if door == "door_west":
        assert not (other[:, 1] > 2.2).any() or not (other[other[:, 1] > 2.2][:, 0] < 1.6).any()
    else:
        assert not (other[:, 0] > 2.2).any() or not (other[other[:, 0] > 2.2][:, 1] < 1.6).any()


def test_a_kidnapped_robot_finds_itself_on_the_map_and_goes_on(corridor):
    _, outcome = drives(corridor, {"events": [{"at_s": 6.0, "kidnap": {"x": 4.3, "y": 1.0, "yaw": 0.0}}]})
    for name, d in outcome.items():
        assert d.relocalizations == 1 and d.reached_goal and d.collisions == 0, (name, d.reason)
        # the scans it took while still driving on the old estimate were not put into the costmap
        assert d.recoveries == 0 and d.replans == 1, name


def test_a_robot_that_cannot_find_itself_again_ends_lost_without_driving_on(corridor):
    config = build(NavConfig, {"planning_repeats": 1, "matcher": {"relocalize_margin": 0.0}})
    _, outcome = drives(
        corridor,
        {"events": [{"at_s": 6.0, "kidnap": {"x": 4.3, "y": 1.0, "yaw": 0.0}}]},
        ("astar",),
        config=config,
    )
    d = outcome["astar"]
    assert d.status.value == "lost" and d.relocalizations == 0 and d.collisions == 0
    # (a zero margin makes every global match ambiguous)
    # it drives on for the three scans (0.55 s) it takes to call itself lost, and brakes ...
    after = d.true_poses[d.times > 6.0]
    assert max(abs(after[:, 0] - 4.3).max(), abs(after[:, 1] - 1.0).max()) < 0.4
    # ... then turns on the spot, looking, and drives nowhere
    looking = d.true_poses[d.times > 7.5]
    assert len(looking) > 20 and abs(looking[:, :2] - looking[0, :2]).max() < 0.02


def test_a_box_on_the_goal_ends_goal_unreachable_not_a_traceback(corridor):
    world, _ = corridor
    box = {"center": [world.goal.x, world.goal.y], "size": [0.3, 0.3]}
    _, outcome = drives(corridor, {"events": [{"at_s": 1.0, "add_box": box}]}, ("astar", "global_planner"))
    for name, d in outcome.items():
        assert d.status.value == "goal_unreachable", name


def test_the_same_seed_and_faults_give_the_same_figures(corridor):
    data = {
        "lidar": {"dropout": 0.2, "noise_scale": 2.0, "spurious_rate": 0.01},
        "wheels": {"slip_patches": [{"on_path": 0.3, "radius": 0.4, "traction": 0.3}]},
        "events": [{"at_s": 2.0, "add_box": {"on_path": 0.5, "size": [0.4, 0.4]}}],
    }
    a, _ = drives(corridor, data, ("tnapf",), seed=4)
    b, _ = drives(corridor, data, ("tnapf",), seed=4)
    as_data = [without_wall_clock(json.loads(json.dumps(r.table))) for r in (a, b)]
    assert as_data[0] == as_data[1]


def test_scans_too_late_to_drive_on_end_the_drive_sensor_stale_without_touching_anything(corridor):
    _, outcome = drives(corridor, {"lidar": {"latency_s": 0.8}}, ("astar",))
    d = outcome["astar"]
    assert d.status.value == "sensor_stale" and d.collisions == 0
    # it stood from the first stale moment (0.6 s, a few cm on) and gave up 5 s later
    assert d.driven_length_cm < 10.0 and d.end_time_s == pytest.approx(0.6 + 5.0, abs=0.1)


def test_the_recovery_limit_holds_when_the_command_check_backs_the_robot_up():
    # Inflated by less than the robot's radius, the warehouse's paths pass where the base does
    # not fit, so the command check refuses to go on and backs up, again and again. Those
    # back-ups are recoveries too: the drive ends blocked after max_recoveries of them, not at
    # the time limit after dozens (47, before they were counted against the limit).
    world = load_world(resolve_world("warehouse"))
    # the planners see the robot as a 5 cm disc (a negative padding): only the drive's own
    # command check and back-ups stand between it and the walls
    config = NavConfig(planning_repeats=1, costmap=CostmapConfig(footprint_padding=0.05 - 0.176))
    run = run_world(world, ("tnapf",), seed=0, grid=rasterize(world, 0.05), map_source="truth", config=config)
    d = run.metrics.planners["tnapf"].drive
    assert d.status.value == "blocked" and d.collisions == 0, d.reason
    assert d.recoveries == sum(d.recovery_counts.values()) == config.behaviors.number_of_retries
    assert d.end_time_s < config.max_drive_time / 2

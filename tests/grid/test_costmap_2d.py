"""The layered Costmap2D: bit-identical to make_cost_grid without marks, to the drive's replan grid
with them, and costmap_2d's decay checked against an independent distance transform and by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from tnapf_sim.config_tree import build
from tnapf_sim.errors import ConfigError
from tnapf_sim.grid.costmap import LETHAL_OBSTACLE, CostGrid, make_cost_grid
from tnapf_sim.grid.costmap_2d import Costmap2D
from tnapf_sim.grid.costmap_config import CostmapConfig
from tnapf_sim.grid.layers import LayerBase
from tnapf_sim.grid.obstacle_layer import ObstacleLayer as DriveObstacleLayer
from tnapf_sim.grid.obstacle_layer import speckle_filter
from tnapf_sim.grid.occupancy import UNKNOWN, OccupancyGrid
from tnapf_sim.sim.config import RobotConfig
from tnapf_sim.types import Footprint, Pose2D, Scan
from tnapf_sim.world import available_worlds, load_world, rasterize, resolve_world

KOBUKI = RobotConfig().footprint
STATIC_INFLATION = ("static_layer", "inflation_layer")
ANGLES = -math.pi + 2 * math.pi * np.arange(360) / 360


def far(x, y):
    return np.full(np.shape(x), 10.0)


def world_raster(name: str, unknown_patches: bool = False) -> OccupancyGrid:
    grid = rasterize(load_world(resolve_world(name)), 0.05)
    if not unknown_patches:
        return grid
    cells = grid.cells.copy()
    rng = np.random.default_rng(len(name))
    for _ in range(6):  # a mapper's unknown holes and its unexplored border
        r, c = rng.integers(0, grid.height - 8), rng.integers(0, grid.width - 8)
        cells[r : r + 8, c : c + 8] = UNKNOWN
    cells[:, :3] = UNKNOWN
    return grid.with_cells(cells)


@pytest.mark.parametrize("unknown_is_blocked", [True, False])
@pytest.mark.parametrize("name", available_worlds())
def test_static_and_inflation_layers_equal_make_cost_grid_on_every_shipped_world(name, unknown_is_blocked):
    grid = world_raster(name, unknown_patches=True)
    ref = make_cost_grid(grid, 0.1, 0.25, max(0.55, 0.25), 10.0, unknown_is_blocked)  # the pipeline's call
    for plugins in (STATIC_INFLATION, CostmapConfig().plugins):  # an empty obstacle layer adds nothing
        config = CostmapConfig(unknown_is_blocked=unknown_is_blocked, plugins=plugins)
        got = Costmap2D(grid, KOBUKI, config).cost_grid()
        assert got.costs.dtype == np.uint8 and np.array_equal(got.costs, ref.costs)
        assert np.array_equal(got.grid.cells, ref.grid.cells) and got.grid.origin == ref.grid.origin
        assert got.grid.resolution == ref.grid.resolution
        assert (got.inscribed_radius, got.inflation_radius, got.cost_scaling_factor) == (0.25, 0.55, 10.0)


def scan_with_box(distance: float, yaw_deg: int, half_width_deg: int = 8) -> Scan:
    """A box face ``distance`` ahead over a few beams around ``yaw_deg``; nothing else in range."""
    r = np.full(360, np.inf)
    beams = np.arange(180 + yaw_deg - half_width_deg, 181 + yaw_deg + half_width_deg) % 360
    r[beams] = distance / np.cos(ANGLES[beams] - math.radians(yaw_deg))
    return Scan(0.0, ANGLES, r, np.isfinite(r), 0.15, 12.0)


def drive_replan_grid(ref: CostGrid, layer: DriveObstacleLayer) -> CostGrid:
    """What navigation._replan builds by hand today from the cost grid and the obstacle layer."""
    blocked = layer.blocked
    grid = OccupancyGrid.from_blocked(blocked, ref.grid.resolution, ref.grid.origin)
    return CostGrid(np.where(blocked, LETHAL_OBSTACLE, ref.costs).astype(np.uint8), grid)


@pytest.mark.parametrize("unknown_is_blocked", [True, False])
@pytest.mark.parametrize("name", ["corridor", "warehouse"])
def test_marks_give_the_drives_replan_grid_bit_for_bit(name, unknown_is_blocked):
    grid = world_raster(name, unknown_patches=True)
    ref = make_cost_grid(grid, 0.1, 0.25, 0.55, 10.0, unknown_is_blocked)
    drive_layer = DriveObstacleLayer(ref.grid, ref.grid.blocked(unknown_is_blocked), 0.25, far)
    costmap = Costmap2D(grid, KOBUKI, CostmapConfig(unknown_is_blocked=unknown_is_blocked), explained=far)
    field = ndimage.distance_transform_edt(ref.costs == 0)
    row, col = np.unravel_index(np.argmax(field), field.shape)  # the most open cell
    pose = Pose2D(*ref.grid.cell_to_world(row, col), 0.3)
    steps = [
        ("scan", scan_with_box(0.8, 0)),
        ("scan", scan_with_box(1.2, 90)),
        ("scan", scan_with_box(2.0, 0)),
    ]
    steps += [("force", scan_with_box(0.6, 180)), ("clear", None), ("scan", scan_with_box(1.0, -45))]
    for kind, scan in steps:
        if kind == "scan":
            changed = drive_layer.update(scan, pose)
            assert costmap.update(scan, pose) == changed
        elif kind == "force":
            drive_layer.force_marks(scan, pose, 1.5)
            costmap.layer("obstacle_layer").force_marks(scan, pose, 1.5)
        else:
            assert costmap.clear() == drive_layer.clear()
        want = drive_replan_grid(ref, drive_layer)
        got = costmap.cost_grid(blocked_as_lethal=True)
        assert np.array_equal(got.costs, want.costs) and np.array_equal(got.grid.cells, want.grid.cells)
        assert np.array_equal(costmap.blocked, drive_layer.blocked)
        # the marks are blocked out to the inscribed radius, not re-inflated: every other cell
        # keeps the static map's cost
        grown = costmap.layer("obstacle_layer").blocked
        assert np.array_equal(grown | ref.grid.blocked(unknown_is_blocked), drive_layer.blocked)
        assert np.array_equal(costmap.costs, np.where(grown, LETHAL_OBSTACLE, ref.costs))
    assert costmap.layer("obstacle_layer").marks.any()


def test_nav2_order_inflates_the_marks_as_it_inflates_the_map():
    blocked = np.zeros((30, 30), bool)
    grid = OccupancyGrid.from_blocked(blocked, 0.1)
    nav2 = CostmapConfig(plugins=("static_layer", "obstacle_layer", "inflation_layer"))
    costmap = Costmap2D(grid, KOBUKI, nav2, explained=far)
    # three beams (a lone one is the speckle filter's) ending in one cell, 1 m ahead
    assert costmap.update(scan_with_box(1.0, 0, half_width_deg=1), Pose2D(1.05, 1.55, 0.0))
    marks = costmap.layer("obstacle_layer").marks
    assert marks.sum() == 1 and marks[15, 20]
    blocked[15, 20] = True
    want = make_cost_grid(OccupancyGrid.from_blocked(blocked, 0.1), 0.1, 0.25, 0.55, 10.0)
    assert np.array_equal(costmap.costs, want.costs)


def test_a_layer_of_ones_own_is_inflated_when_it_comes_before_the_inflation():
    class KeepOut(LayerBase):
        name = "keep_out"

        def update_costs(self, master):
            master[5:8, 5:8] = LETHAL_OBSTACLE

    grid = OccupancyGrid.from_blocked(np.zeros((20, 20), bool), 0.1)
    from tnapf_sim.grid.layers import InflationLayer, StaticLayer

    costmap = Costmap2D(grid, KOBUKI, layers=[StaticLayer(), KeepOut(), InflationLayer()])
    blocked = np.zeros((20, 20), bool)
    blocked[5:8, 5:8] = True
    want = make_cost_grid(OccupancyGrid.from_blocked(blocked, 0.1), 0.1, 0.25, 0.55, 10.0)
    assert np.array_equal(costmap.costs, want.costs) and costmap.layer("keep_out").name == "keep_out"
    with pytest.raises(KeyError, match="no costmap layer 'keep_ot'.*did you mean 'keep_out'"):
        costmap.layer("keep_ot")


def test_costs_are_composed_again_only_when_a_layer_changed():
    grid = OccupancyGrid.from_blocked(np.zeros((30, 30), bool), 0.1)
    costmap = Costmap2D(grid, KOBUKI, explained=far)
    first = costmap.costs
    assert not costmap.update(scan_with_box(2.9, 0), Pose2D(1.5, 1.5))  # beyond obstacle_range
    assert costmap.costs is first and not first.flags.writeable
    assert costmap.update(scan_with_box(1.0, 0), Pose2D(1.5, 1.5))
    assert costmap.costs is not first and costmap.blocked.any()
    assert not costmap.clear("static_layer") and costmap.blocked.any()  # the map is not clearable
    assert costmap.clear("obstacle_layer") and not costmap.blocked.any() and not costmap.clear()


def expected_costs(blocked, resolution, inscribed, inflation_radius, factor):
    """costmap_2d's rule from an independent distance transform."""
    d = ndimage.distance_transform_edt(~blocked) * resolution
    reach = math.ceil(inflation_radius / resolution - 1e-9) * resolution
    decay = np.floor(252 * np.exp(-factor * np.maximum(d - inscribed, 0)))
    want = np.where(d <= inscribed + 1e-9, 253, np.where(d <= reach + 1e-9, decay, 0))
    return np.where(d == 0, 254, want).astype(np.uint8)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_inflation_decay_follows_the_distance_transform_on_hand_made_maps(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((25, 35)) < 0.03
    blocked[0, :] = True
    grid = OccupancyGrid.from_blocked(blocked, 0.1)
    for padding, radius, factor in ((0.074, 0.55, 10.0), (0.024, 0.8, 3.0), (0.0, 0.176, 5.0)):
        config = CostmapConfig(footprint_padding=padding, inflation_radius=radius, cost_scaling_factor=factor)
        costmap = Costmap2D(grid, KOBUKI, config)
        inscribed = 0.176 + padding
        assert np.array_equal(costmap.costs, expected_costs(blocked, 0.1, inscribed, radius, factor))


def test_inflation_costs_worked_by_hand():
    blocked = np.zeros((21, 21), bool)
    blocked[10, 10] = True
    costs = Costmap2D(OccupancyGrid.from_blocked(blocked, 0.1), KOBUKI).costs
    # 252 e^(-10 (d - 0.25)), truncated: d 0.3 -> 152.8, 0.4 -> 56.2, 0.5 -> 20.7, 0.6 -> 7.6,
    # sqrt(0.1^2 + 0.3^2) = 0.316 -> 130.0 - 0.05 = 129.96
    assert (costs[10, 10], costs[10, 12], costs[11, 12]) == (254, 253, 253)  # 0, 0.2, 0.224 m
    assert (costs[10, 13], costs[10, 14], costs[10, 15], costs[10, 16]) == (152, 56, 20, 7)
    assert costs[11, 13] == 129 and costs[10, 17] == 0 and costs[11, 16] == 0  # 0.7, 0.608 > 0.6


def test_settings_are_checked_where_configured_with_one_line_errors():
    grid = OccupancyGrid.from_blocked(np.zeros((5, 5), bool), 0.1)
    with pytest.raises(
        ConfigError, match=r"^costmap.inflation_radius 0.2 m is below the inscribed radius 0.25 m"
    ):
        Costmap2D(grid, KOBUKI, CostmapConfig(inflation_radius=0.2))
    with pytest.raises(
        ConfigError, match=r"^costmap.footprint_padding 0.074 m differs from the footprint's own"
    ):
        Costmap2D(grid, Footprint(robot_radius=0.176, footprint_padding=0.05))
    cases = {
        "cost_scaling_factor": (-1.0, "costmap.cost_scaling_factor must be a non-negative number"),
        "resolution": (0.0, "costmap.resolution must be a positive number"),
        "obstacle_range": (-2.5, "costmap.obstacle_range must be a positive number"),
        "raytrace_range": (float("nan"), "costmap.raytrace_range: expected a number"),
        "plugins": (("static_layer", "inflaton_layer"), "unknown layer 'inflaton_layer'.*'inflation_layer'"),
    }
    for key, (value, message) in cases.items():
        with pytest.raises(ConfigError, match=message) as err:
            build(CostmapConfig, {key: value}, "costmap")
        assert "\n" not in str(err.value) and key.split("_")[0] in str(err.value)
    with pytest.raises(ConfigError, match="costmap.inscribed_radius: unknown key"):
        build(CostmapConfig, {"inscribed_radius": 0.3}, "costmap")  # derived, never a setting
    assert build(CostmapConfig, {"plugins": ["static_layer"]}, "costmap").plugins == ("static_layer",)


def test_the_speckle_filter_is_idempotent_so_a_filtered_scan_may_be_given():
    r = np.full(360, np.inf)
    r[100:110] = 1.0
    r[200] = 2.0  # a lone return
    r[300:302] = (3.0, 3.05)
    raw = Scan(0.0, ANGLES, r, np.isfinite(r), 0.15, 12.0)
    once = speckle_filter(raw, 0.1)
    twice = speckle_filter(once, 0.1)
    assert once.valid.sum() == 12 and np.array_equal(once.valid, twice.valid)
    assert np.array_equal(once.ranges, twice.ranges, equal_nan=True)
    from tnapf_sim.grid import Costmap2D as Lazy

    assert Lazy is Costmap2D

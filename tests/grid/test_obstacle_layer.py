"""The obstacle layer (marking and clearing by ray tracing), the speckle filter, and the projection
the driver checks commands with: each against geometry worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tnapf_sim.control.pure_pursuit import projected_positions
from tnapf_sim.grid.obstacle_layer import ObstacleLayer, speckle_filter
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.types import Pose2D, Scan, Twist2D

ANGLES = -math.pi + 2 * math.pi * np.arange(360) / 360


def scan(ranges) -> Scan:
    ranges = np.asarray(ranges, dtype=float)
    return Scan(0.0, ANGLES, ranges, np.isfinite(ranges), 0.15, 12.0)


def layer(explained=None) -> ObstacleLayer:
    """An empty 4 m x 4 m room of 0.1 m cells, nothing mapped."""
    grid = OccupancyGrid.from_blocked(np.zeros((40, 40), dtype=bool), resolution=0.1)
    far = explained or (lambda x, y: np.full(np.shape(x), 10.0))
    return ObstacleLayer(grid, grid.blocked(), inflation_radius=0.25, explained=far)


def wall_ahead(distance: float, half_width_deg: int = 10) -> np.ndarray:
    """Returns at ``distance`` over the beams within ``half_width_deg`` of straight ahead."""
    r = np.full(360, np.inf)
    r[180 - half_width_deg : 181 + half_width_deg] = distance / np.cos(
        ANGLES[180 - half_width_deg : 181 + half_width_deg]
    )
    return r


def test_returns_mark_their_cells_and_block_the_inflation_round_them():
    lay = layer()
    assert lay.update(scan(wall_ahead(1.0)), Pose2D(1.0, 2.0, 0.0))
    row, col = lay.costmap.world_to_cell(2.0, 2.0)
    assert lay.marks[row, col] and lay.marks.sum() >= 3
    # the cell 0.3 m in front of the wall is free; 0.2 m in front is within the inflation
    assert (
        not lay.blocked[lay.costmap.world_to_cell(1.65, 2.0)]
        and lay.blocked[lay.costmap.world_to_cell(1.8, 2.0)]
    )


def test_a_box_that_leaves_is_cleared_by_the_beams_through_where_it_stood():
    lay = layer()
    lay.update(scan(wall_ahead(1.0)), Pose2D(1.0, 2.0, 0.0))
    assert lay.marks.any()
    assert lay.update(scan(wall_ahead(2.5)), Pose2D(1.0, 2.0, 0.0))  # now the wall behind it
    assert not lay.marks[lay.costmap.world_to_cell(2.0, 2.0)]
    assert lay.marks[lay.costmap.world_to_cell(3.5, 2.0)]
    assert not lay.update(scan(wall_ahead(2.5)), Pose2D(1.0, 2.0, 0.0))  # nothing new


def test_what_the_map_explains_and_what_is_out_of_range_is_not_marked():
    explained = layer(lambda x, y: np.zeros(np.shape(x)))  # everything is on the map already
    assert not explained.update(scan(wall_ahead(1.0)), Pose2D(1.0, 2.0, 0.0))
    lay = layer()
    assert not lay.update(scan(wall_ahead(2.7)), Pose2D(0.5, 2.0, 0.0))  # beyond obstacle_range 2.5


def test_forced_marks_and_clear():
    lay = layer(lambda x, y: np.zeros(np.shape(x)))
    lay.force_marks(scan(wall_ahead(0.5)), Pose2D(1.0, 2.0, 0.0), reach=1.5)
    assert lay.marks[lay.costmap.world_to_cell(1.5, 2.0)]
    assert lay.clear() and not lay.marks.any() and not lay.blocked.any()


def test_distance_to_marks_is_to_cell_centres_within_the_reach():
    lay = layer()
    lay.update(scan(wall_ahead(1.0, 0)), Pose2D(1.0, 2.05, 0.0))  # one beam: the cell (20, 20)
    d = lay.distance_to_marks(np.array([1.55, 2.05, 0.5]), np.array([2.05, 2.65, 2.05]), reach=0.7)
    assert d[0] == pytest.approx(0.5) and d[1] == pytest.approx(0.6) and d[2] == math.inf


def test_the_speckle_filter_keeps_solids_and_drops_lone_returns():
    r = wall_ahead(1.0)
    r[10] = 3.0  # a lone false return
    r[100], r[101] = 2.0, 2.05  # two neighbours that agree: a thin post
    out = speckle_filter(scan(r), 0.1)
    assert not out.valid[10] and np.isnan(out.ranges[10])
    assert out.valid[100] and out.valid[101] and out.valid[175:186].all()
    assert out.valid.sum() == scan(r).valid.sum() - 1
    assert speckle_filter(scan(wall_ahead(1.0)), 0.1).valid.sum() == scan(wall_ahead(1.0)).valid.sum()


def test_projected_positions_follow_the_arc():
    pts = projected_positions(Pose2D(1.0, 2.0, 0.0), Twist2D(0.5, 0.0), 1.0)
    assert len(pts) == 20 and pts[-1] == pytest.approx((1.5, 2.0))
    quarter = projected_positions(Pose2D(0.0, 0.0, 0.0), Twist2D(0.5 * math.pi / 2, math.pi / 2), 1.0)
    assert quarter[-1] == pytest.approx((0.5, 0.5))  # a quarter circle of radius 0.5, turning left
    assert np.allclose(np.hypot(quarter[:, 0], quarter[:, 1] - 0.5), 0.5)

import math

import numpy as np
import pytest

from tnapf_sim.errors import GridError
from tnapf_sim.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid, is_reachable


def test_world_cell_round_trip_with_origin_and_yaw():
    g = OccupancyGrid(np.zeros((10, 20), np.uint8), resolution=0.1, origin=(1.0, -2.0, math.pi / 2))
    for r, c in [(0, 0), (3, 7), (9, 19)]:
        x, y = g.cell_to_world(r, c)
        assert g.world_to_cell(x, y) == (r, c)
    # yaw pi/2: the grid's +col axis points along world +y
    assert g.cell_to_world(0, 0) == pytest.approx((1.0 - 0.05, -2.0 + 0.05))


def test_row_zero_is_bottom_like_ros():
    g = OccupancyGrid(np.zeros((4, 4), np.uint8), resolution=0.5, origin=(0.0, 0.0, 0.0))
    assert g.world_to_cell(0.1, 0.1) == (0, 0)
    assert g.world_to_cell(0.1, 1.9) == (3, 0)
    assert g.world_to_cell(-0.1, 0.1) == (0, -1)
    np.testing.assert_allclose(g.cells_to_world([[3, 1]]), [[0.75, 1.75]])


def test_unknown_is_its_own_state():
    cells = np.array([[FREE, OCCUPIED, UNKNOWN]], np.uint8)
    g = OccupancyGrid(cells)
    assert g.unknown.tolist() == [[False, False, True]]
    assert g.blocked().tolist() == [[False, True, True]]
    assert g.blocked(unknown_is_blocked=False).tolist() == [[False, True, False]]
    assert not g.cells.flags.writeable


def test_inflation_uses_euclidean_centre_distance():
    blocked = np.zeros((9, 9), bool)
    blocked[4, 4] = True
    g = OccupancyGrid.from_blocked(blocked, resolution=0.1)
    inflated = g.inflate(0.15)
    # within 0.15 m: the 4 orthogonal (0.1) and 4 diagonal (0.141) neighbours, not (4, 6) at 0.2
    assert inflated.occupied.sum() == 9
    assert inflated.occupied[3:6, 3:6].all() and not inflated.occupied[4, 6]
    assert g.inflate(0.2).occupied.sum() == 13
    assert g.inflate(0).occupied.sum() == 1


def test_inflation_keeps_unknown_cells_unknown():
    cells = np.zeros((3, 5), np.uint8)
    cells[1, 0] = UNKNOWN
    out = OccupancyGrid(cells, resolution=1.0).inflate(1.0)
    assert out.cells[1, 0] == UNKNOWN and out.cells[1, 1] == OCCUPIED and out.cells[1, 3] == FREE


@pytest.mark.parametrize(
    "cells, kwargs, match",
    [
        (np.zeros((0, 3), np.uint8), {}, "non-empty 2-D"),
        (np.zeros(5, np.uint8), {}, "non-empty 2-D"),
        (np.zeros((2, 2), np.int64), {}, "uint8"),
        (np.full((2, 2), 7, np.uint8), {}, r"cell \[0, 0\] holds 7"),
        (np.zeros((2, 2), np.uint8), {"resolution": 0.0}, "resolution"),
        (np.zeros((2, 2), np.uint8), {"origin": (0.0, float("nan"), 0.0)}, "origin"),
        (np.zeros((2, 2), np.uint8), {"surface": np.zeros((2, 2))}, r"surface must have shape \(2, 2, 2\)"),
        (np.zeros((2, 2), np.uint8), {"resolution": 0.1, "surface": np.full((2, 2, 2), 0.06)}, "within"),
    ],
)
def test_bad_grids_are_clear_errors(cells, kwargs, match):
    with pytest.raises(GridError, match=match):
        OccupancyGrid(cells, **kwargs)


def test_the_surface_is_the_grids_own_and_goes_with_its_cells_only():
    surface = np.full((2, 2, 2), np.nan, np.float32)
    surface[0, 1] = (0.02, -0.05)
    grid = OccupancyGrid(np.zeros((2, 2), np.uint8), resolution=0.1, surface=surface)
    surface[0, 1] = 0.0  # the caller's array: the grid took a copy
    assert grid.surface[0, 1].tolist() == pytest.approx([0.02, -0.05])
    assert not grid.surface.flags.writeable
    assert grid.with_cells(grid.cells).surface is None  # other contents, no surface


def test_reachability_depends_on_corner_policy():
    blocked = np.array([[0, 1], [1, 0]], bool)
    assert not is_reachable(blocked, (0, 0), (1, 1), "forbid")
    assert not is_reachable(blocked, (0, 0), (1, 1), "allow_one")
    assert is_reachable(blocked, (0, 0), (1, 1), "allow")

"""The costmap_2d-style cost grid: inflation costs and counts re-derived from costmap_2d's rules."""

import math

import numpy as np
import pytest

from tnapf_sim.errors import GridError
from tnapf_sim.grid.costmap import CostGrid, make_cost_grid, make_costmap
from tnapf_sim.grid.occupancy import OccupancyGrid


def single_obstacle(size=21, resolution=0.1):
    blocked = np.zeros((size, size), bool)
    blocked[size // 2, size // 2] = True
    return OccupancyGrid.from_blocked(blocked, resolution=resolution)


def test_costs_by_distance_follow_costmap_2ds_inflation_formula():
    grid = make_cost_grid(
        single_obstacle(), 0.1, inscribed_radius=0.25, inflation_radius=0.55, cost_scaling_factor=10.0
    )
    costs = grid.costs
    r, c = np.indices(costs.shape)
    d = 0.1 * np.hypot(r - 10, c - 10)
    for cell in zip(*np.nonzero(d > 0), strict=True):
        dist = d[cell]
        if dist <= 0.25 + 1e-12:
            want = 253
        elif dist <= 0.6 + 1e-12:  # inflated out to ceil(0.55 / 0.1) = 6 cells, as costmap_2d
            want = int(252 * math.exp(-10.0 * (dist - 0.25)))
        else:
            want = 0
        assert costs[cell] == want, (cell, dist)
    assert costs[10, 10] == 254
    # one lethal cell; inscribed at 1, sqrt 2, 2 and sqrt 5 cells: 4 + 4 + 4 + 8
    assert (costs == 254).sum() == 1 and (costs == 253).sum() == 20
    assert costs[10, 13] == 152 and costs[10, 16] == 7 and costs[11, 16] == 0


def test_binary_view_blocks_lethal_and_inscribed_cells_like_the_binary_costmap():
    rng = np.random.default_rng(3)
    cells = np.where(rng.random((40, 50)) < 0.05, 100, 0).astype(np.uint8)
    cells[:3, :] = 255  # unknown
    grid = OccupancyGrid(cells, resolution=0.05)
    cost = make_cost_grid(grid, 0.1, inscribed_radius=0.25, inflation_radius=0.55)
    binary = make_costmap(grid, 0.1, 0.25)
    assert (cost.grid.blocked() == binary.blocked()).all()
    assert (cost.grid.unknown == binary.unknown).all()
    assert ((cost.costs >= 253) == (binary.blocked() & ~binary.unknown | binary.unknown)).all()
    open_unknown = make_cost_grid(grid, 0.1, unknown_is_blocked=False)
    assert (open_unknown.costs[open_unknown.grid.unknown] == 255).all()


def test_bad_inflation_settings_are_one_line_errors():
    with pytest.raises(GridError, match="inflation_radius 0.1 m must be at least the inscribed radius 0.25"):
        make_cost_grid(single_obstacle(), 0.1, inscribed_radius=0.25, inflation_radius=0.1)
    with pytest.raises(GridError, match="cost_scaling_factor must be a non-negative number"):
        make_cost_grid(single_obstacle(), 0.1, cost_scaling_factor=float("nan"))
    free = CostGrid.from_blocked(np.zeros((3, 3), bool))
    assert free.costs.max() == 0 and free.shape == (3, 3)

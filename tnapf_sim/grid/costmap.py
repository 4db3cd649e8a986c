"""From a SLAM map to the grid a planner searches: resampling and inflation, as a ROS costmap does."""

from __future__ import annotations

import math

import numpy as np

from tnapf_sim.errors import GridError
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid


def resample(grid: OccupancyGrid, resolution: float) -> OccupancyGrid:
    """The same area at a coarser ``resolution`` (an integer multiple of the grid's).

    A coarse cell is occupied if any fine cell in it is, else unknown if any is unknown, else free:
    the conservative choice, so that no obstacle vanishes between two coarse cells.
    """
    factor = resolution / grid.resolution
    k = round(factor)
    if k < 1 or abs(factor - k) > 1e-6:
        raise GridError(
            f"planning resolution {resolution:g} m must be a whole multiple of the map's "
            f"{grid.resolution:g} m"
        )
    if k == 1:
        return grid
    h, w = math.ceil(grid.height / k), math.ceil(grid.width / k)
    padded = np.full((h * k, w * k), UNKNOWN, dtype=np.uint8)
    padded[: grid.height, : grid.width] = grid.cells
    blocks = padded.reshape(h, k, w, k)
    occupied = (blocks == OCCUPIED).any(axis=(1, 3))
    unknown = (blocks == UNKNOWN).any(axis=(1, 3))
    cells = np.where(occupied, OCCUPIED, np.where(unknown, UNKNOWN, FREE)).astype(np.uint8)
    return OccupancyGrid(cells, grid.resolution * k, grid.origin)


def make_costmap(
    grid: OccupancyGrid,
    resolution: float = 0.1,
    inflation_radius: float = 0.25,
    unknown_is_blocked: bool = True,
) -> OccupancyGrid:
    """Planning grid: ``grid`` resampled to ``resolution`` and inflated by ``inflation_radius``.

    Inflation marks occupied every known cell whose centre lies within the radius of a blocked
    cell (unknown counts as blocked when ``unknown_is_blocked``), so that the robot can be planned
    as a point. The radius is the robot's (0.176 m for the Kobuki) plus a safety margin.
    """
    return resample(grid, resolution).inflate(inflation_radius, unknown_is_blocked=unknown_is_blocked)

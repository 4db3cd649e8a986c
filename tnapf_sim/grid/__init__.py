"""Occupancy grids, the move set, map readers and random maps."""

from tnapf_sim.grid.moves import CORNER_CUTTING, DIRECTIONS, is_reachable
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = ["CORNER_CUTTING", "DIRECTIONS", "FREE", "OCCUPIED", "UNKNOWN", "OccupancyGrid", "is_reachable"]

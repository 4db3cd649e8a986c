"""Occupancy grids, the move set, map readers, random maps and the layered costmap."""

from tnapf_sim.grid.moves import CORNER_CUTTING, DIRECTIONS, is_reachable
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

#: Imported on first use: the obstacle layer's ray tracing compiles with numba.
_LAZY = {"Costmap2D": "tnapf_sim.grid.costmap_2d", "CostmapConfig": "tnapf_sim.grid.costmap_config"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'tnapf_sim.grid' has no attribute {name!r}")


__all__ = [
    "CORNER_CUTTING",
    "DIRECTIONS",
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "Costmap2D",
    "CostmapConfig",
    "OccupancyGrid",
    "is_reachable",
]

"""Occupancy grids, the move set, map readers, random maps and the layered costmap."""

from pathlib import Path

from tnapf_sim.grid.moves import CORNER_CUTTING, DIRECTIONS, is_reachable
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

_HERE = Path(__file__).resolve().parent
#: The files this package's compiled kernels are built from: numba's cache of each of them is
#: keyed on the content of all (``kernel_cache``), so an edit of either recompiles both and a
#: cache compiled in another tree (a wheel's build) is valid here. Neither compiles in code from
#: another file.
KERNEL_SOURCES = (_HERE / "_random_maps_kernel.py", _HERE / "obstacle_layer.py")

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
    "KERNEL_SOURCES",
    "Costmap2D",
    "CostmapConfig",
    "OccupancyGrid",
    "is_reachable",
]

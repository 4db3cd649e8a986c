"""One planning request, checked: :class:`PlanningProblem`, what every planner function receives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from tnapf_sim.errors import GridError, OccupiedCellError, OutOfBoundsError, PlanningError
from tnapf_sim.grid.costmap import CostGrid
from tnapf_sim.grid.occupancy import OccupancyGrid

Cell = tuple[int, int]


@runtime_checkable
class CostGridSource(Protocol):
    """Anything that can give the cost grid to plan on (a layered costmap, for one)."""

    def cost_grid(self) -> CostGrid: ...


#: What a planner accepts as its map.
Costmap = CostGrid | OccupancyGrid | np.ndarray | CostGridSource


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """A request that :func:`make_problem` has checked.

    Attributes:
        blocked: ``(H, W)`` C-contiguous uint8, non-zero where a cell may not be entered (occupied
            or unknown cells of an OccupancyGrid; lethal, inscribed and unknown ones of a CostGrid).
        start, goal: free ``(row, col)`` cells inside the grid.
        resolution: metres per cell (1 for a bare array, so metres equal cells).
        costmap: the map as given (a :class:`CostGridSource` replaced by its CostGrid), for the
            planners that read costs rather than the blocked mask.
    """

    blocked: np.ndarray
    start: Cell
    goal: Cell
    resolution: float
    costmap: CostGrid | OccupancyGrid | np.ndarray


def as_blocked(grid: CostGrid | OccupancyGrid | np.ndarray) -> tuple[np.ndarray, float]:
    """The uint8 blocked mask and the resolution of a map."""
    if (
        type(grid) is np.ndarray
        and grid.dtype == bool
        and grid.ndim == 2
        and grid.size
        and grid.flags.c_contiguous
    ):
        return grid.view(np.uint8), 1.0  # the common case first (see below)
    if isinstance(grid, CostGrid):
        grid = grid.grid
    if isinstance(grid, OccupancyGrid):
        return np.ascontiguousarray(grid.blocked(unknown_is_blocked=True), dtype=np.uint8), grid.resolution
    arr = np.asarray(grid)
    if arr.dtype == bool and arr.ndim == 2 and arr.size and arr.flags.c_contiguous:
        return arr.view(np.uint8), 1.0  # 0 and 1 already: no copy (no kernel writes to it)
    if arr.ndim != 2 or arr.size == 0:
        raise GridError(f"grid must be a non-empty 2-D array or an OccupancyGrid, got shape {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise GridError(f"grid array must be boolean or numeric (non-zero = blocked), got dtype {arr.dtype}")
    if arr.dtype == bool:
        return np.ascontiguousarray(arr).view(np.uint8), 1.0
    return np.ascontiguousarray(arr != 0, dtype=np.uint8), 1.0


def as_cell(name: str, cell: Any, shape: tuple[int, int], blocked: np.ndarray) -> Cell:
    """``cell`` as a free in-grid ``(row, col)``; raises naming ``name`` ("start" or "goal")."""
    if type(cell) is tuple and len(cell) == 2 and type(cell[0]) is int and type(cell[1]) is int:
        r_i, c_i = cell  # the common case, without the conversions (a fifth of a small plan's checks)
        if 0 <= r_i < shape[0] and 0 <= c_i < shape[1] and not blocked[r_i, c_i]:
            return cell
    try:
        r, c = cell
        if isinstance(r, (bool, np.bool_)) or isinstance(c, (bool, np.bool_)):
            raise TypeError
        r_i, c_i = int(r), int(c)
        if r_i != r or c_i != c:
            raise TypeError
    except (TypeError, ValueError):
        raise PlanningError(f"{name} must be a (row, col) pair of integers, got {cell!r}") from None
    if not (0 <= r_i < shape[0] and 0 <= c_i < shape[1]):
        raise OutOfBoundsError(f"{name} cell {(r_i, c_i)} is outside the {shape[0]} x {shape[1]} grid", name)
    if blocked[r_i, c_i]:
        raise OccupiedCellError(f"{name} cell {(r_i, c_i)} is occupied (or unknown)", name)
    return r_i, c_i


def make_problem(costmap: Costmap, start: Any, goal: Any) -> PlanningProblem:
    """Check a request. Raises GridError, OutOfBoundsError, OccupiedCellError, PlanningError."""
    if (
        type(costmap) is not np.ndarray
        and not isinstance(costmap, (CostGrid, OccupancyGrid, np.ndarray))
        and isinstance(costmap, CostGridSource)
    ):
        costmap = costmap.cost_grid()
    blocked, resolution = as_blocked(costmap)
    s = as_cell("start", start, blocked.shape, blocked)
    g = as_cell("goal", goal, blocked.shape, blocked)
    # the frozen __init__'s one object.__setattr__ a field, skipped: its values are checked above
    problem = object.__new__(PlanningProblem)
    problem.__dict__.update(blocked=blocked, start=s, goal=g, resolution=resolution, costmap=costmap)
    return problem

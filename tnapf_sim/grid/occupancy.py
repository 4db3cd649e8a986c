"""OccupancyGrid: the one map value every stage hands to the next.

Cells are indexed ``[row, col]``. ``origin`` is the world pose (x, y, yaw) of the lower-left corner
of cell ``[0, 0]`` as in ROS ``nav_msgs/OccupancyGrid``: row ``r`` spans ``y`` from
``origin_y + r * resolution`` upwards, column ``c`` spans ``x`` likewise (before the origin's yaw
is applied). Row 0 is therefore the *bottom* of the map; image files (PGM) store the top row first
and their readers flip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from tnapf_sim.errors import GridError

#: Cell states. UNKNOWN equals the uint8 view of ROS's -1 so conversions stay trivial.
FREE = np.uint8(0)
OCCUPIED = np.uint8(100)
UNKNOWN = np.uint8(255)
_STATES = (int(FREE), int(OCCUPIED), int(UNKNOWN))


def check_surface(surface: np.ndarray, shape: tuple[int, int], resolution: float) -> np.ndarray:
    """``surface`` as float32, checked as :class:`OccupancyGrid` holds it: an (x, y) offset per
    cell of a ``shape`` grid, each within its cell or NaN. Raises GridError."""
    arr = np.asarray(surface)
    if arr.dtype.kind != "f":
        raise GridError(f"grid surface must hold floating-point offsets, got dtype {arr.dtype}")
    arr = arr.astype(np.float32, copy=False)
    if arr.shape != (*shape, 2):
        raise GridError(
            f"grid surface must have shape {(*shape, 2)} (an x, y offset per cell), got {arr.shape}"
        )
    seen = np.isfinite(arr)
    if (np.abs(arr[seen]) > 0.5 * resolution * (1 + 1e-5)).any():
        raise GridError(f"grid surface offsets must lie within their cells (|offset| <= {resolution / 2} m)")
    return arr


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A 2-D occupancy grid with free, occupied and unknown cells.

    Attributes:
        cells: uint8 array ``[row, col]`` holding FREE, OCCUPIED or UNKNOWN; read-only.
        resolution: metres per cell edge.
        origin: world pose ``(x, y, yaw)`` of the lower-left corner of cell ``[0, 0]``.
        surface: optional float32 array ``[row, col, 2]``: where in each occupied cell the
            surface was seen, as the (x, y) offset (m) of the mean beam end from the cell's
            centre, NaN where no beam ended; read-only. gmapping-lite's maps carry it (its
            scan matcher keeps the same means), and :func:`~tnapf_sim.grid.rosmap.save_map`
            keeps it beside the map's image (a ROS map from elsewhere has none). Any other
            change of contents (:meth:`with_cells`) drops it.
    """

    cells: np.ndarray
    resolution: float = 0.1
    origin: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))
    surface: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells)
        if cells.ndim != 2 or cells.size == 0:
            raise GridError(f"grid cells must be a non-empty 2-D array, got shape {cells.shape}")
        if cells.dtype != np.uint8:
            raise GridError(f"grid cells must be uint8 states, got dtype {cells.dtype}")
        bad = ~np.isin(cells, _STATES)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise GridError(
                f"grid cell [{r}, {c}] holds {cells[r, c]}; expected FREE (0), OCCUPIED (100) "
                "or UNKNOWN (255)"
            )
        res = float(self.resolution)
        if not math.isfinite(res) or res <= 0:
            raise GridError(f"grid resolution must be a positive number of metres, got {res}")
        if len(self.origin) != 3 or not all(math.isfinite(float(v)) for v in self.origin):
            raise GridError(f"grid origin must be three finite numbers (x, y, yaw), got {self.origin}")
        cells = cells.copy() if cells.flags.writeable else cells
        cells.setflags(write=False)
        object.__setattr__(self, "cells", cells)
        if self.surface is not None:
            surface = check_surface(self.surface, cells.shape, res)
            if surface is self.surface and surface.flags.writeable:
                surface = surface.copy()  # as the cells: the grid's own, whoever holds the array
            surface.setflags(write=False)
            object.__setattr__(self, "surface", surface)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", tuple(float(v) for v in self.origin))

    # -- construction -------------------------------------------------------------------------

    @classmethod
    def from_blocked(
        cls,
        blocked: np.ndarray,
        resolution: float = 0.1,
        origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
        unknown: np.ndarray | None = None,
    ) -> OccupancyGrid:
        """Build a grid from a mask of obstacles (non-zero = occupied) and an optional unknown mask."""
        blocked = np.asarray(blocked)
        if blocked.ndim != 2 or blocked.size == 0:
            raise GridError(f"obstacle mask must be a non-empty 2-D array, got shape {blocked.shape}")
        cells = np.where(blocked != 0, OCCUPIED, FREE).astype(np.uint8)
        if unknown is not None:
            unknown = np.asarray(unknown, dtype=bool)
            if unknown.shape != cells.shape:
                raise GridError(f"unknown mask shape {unknown.shape} differs from {cells.shape}")
            cells[unknown] = UNKNOWN
        return cls(cells, resolution, origin)

    def with_cells(self, cells: np.ndarray) -> OccupancyGrid:
        """Same geometry, other contents."""
        return OccupancyGrid(cells, self.resolution, self.origin)

    # -- shape and states -----------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        return self.cells.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return self.cells.shape[0]

    @property
    def width(self) -> int:
        return self.cells.shape[1]

    @property
    def occupied(self) -> np.ndarray:
        return self.cells == OCCUPIED

    @property
    def free(self) -> np.ndarray:
        return self.cells == FREE

    @property
    def unknown(self) -> np.ndarray:
        return self.cells == UNKNOWN

    def blocked(self, unknown_is_blocked: bool = True) -> np.ndarray:
        """Boolean mask of cells a planner must not enter."""
        return self.occupied | self.unknown if unknown_is_blocked else self.occupied

    def contains(self, row: int, col: int) -> bool:
        return 0 <= row < self.height and 0 <= col < self.width

    # -- geometry -------------------------------------------------------------------------------

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """Cell ``(row, col)`` containing world point (x, y); may lie outside the grid."""
        ox, oy, yaw = self.origin
        dx, dy = x - ox, y - oy
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        gx = cos_y * dx + sin_y * dy
        gy = -sin_y * dx + cos_y * dy
        return math.floor(gy / self.resolution), math.floor(gx / self.resolution)

    def cell_to_world(self, row: float, col: float) -> tuple[float, float]:
        """World point (x, y) of the centre of cell ``(row, col)``."""
        ox, oy, yaw = self.origin
        gx = (col + 0.5) * self.resolution
        gy = (row + 0.5) * self.resolution
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        return ox + cos_y * gx - sin_y * gy, oy + sin_y * gx + cos_y * gy

    def cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`cell_to_world` for an ``(N, 2)`` array of ``(row, col)``."""
        cells = np.asarray(cells, dtype=float).reshape(-1, 2)
        ox, oy, yaw = self.origin
        gx = (cells[:, 1] + 0.5) * self.resolution
        gy = (cells[:, 0] + 0.5) * self.resolution
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        return np.column_stack((ox + cos_y * gx - sin_y * gy, oy + sin_y * gx + cos_y * gy))

    # -- inflation ------------------------------------------------------------------------------

    def distance_to_obstacles(self, unknown_is_blocked: bool = True) -> np.ndarray:
        """Euclidean distance (m) from each cell centre to the nearest blocked cell centre.

        Blocked cells get 0. A map with no obstacle at all gets ``inf`` everywhere.
        """
        blocked = self.blocked(unknown_is_blocked)
        if not blocked.any():
            return np.full(self.shape, np.inf)
        return ndimage.distance_transform_edt(~blocked, sampling=self.resolution)

    def inflate(self, radius_m: float, unknown_is_blocked: bool = True) -> OccupancyGrid:
        """Mark OCCUPIED every known cell whose centre lies within ``radius_m`` of a blocked centre.

        This is the configuration-space step that lets a disc robot of that radius be planned as a
        point: a cell stays free only if its centre is farther than the radius from every obstacle
        cell centre. Unknown cells keep their state (so a costmap can still tell them apart).
        """
        radius_m = float(radius_m)
        if not math.isfinite(radius_m) or radius_m < 0:
            raise GridError(f"inflation radius must be a non-negative number of metres, got {radius_m}")
        if radius_m == 0:
            return self
        near = self.distance_to_obstacles(unknown_is_blocked) <= radius_m + 1e-9
        cells = self.cells.copy()
        cells[near & (cells == FREE)] = OCCUPIED
        return self.with_cells(cells)

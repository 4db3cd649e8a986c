"""From a SLAM map to the grid a planner searches: resampling and inflation, as a ROS costmap does."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from tnapf_sim.errors import GridError
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.types import Pose2D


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
            f"{grid.resolution:g} m (navigation.costmap.resolution in a run configuration sets it)"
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


#: costmap_2d's cost values (costmap_2d/cost_values.h).
FREE_SPACE = 0
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255


@dataclass(frozen=True, eq=False)
class CostGrid:
    """A ROS costmap_2d-style cost grid beside its binary view.

    Attributes:
        costs: ``(H, W)`` uint8 in costmap_2d's values: 0 free, 1-252 inflation, 253 inscribed,
            254 lethal, 255 unknown; indexed ``[row, col]`` like ``grid``.
        grid: the binary view with the same geometry: a cell is OCCUPIED when its cost is 253 or
            254 (where a point robot would touch an obstacle), UNKNOWN when 255, FREE otherwise.
            This is the grid the binary planners search: lethal and inscribed cells blocked, as a
            replacement of global_planner's expander sees them.
        inscribed_radius, inflation_radius, cost_scaling_factor: how it was inflated (m, m, 1/m).
    """

    costs: np.ndarray
    grid: OccupancyGrid
    inscribed_radius: float = 0.0
    inflation_radius: float = 0.0
    cost_scaling_factor: float = 0.0

    @property
    def resolution(self) -> float:
        return self.grid.resolution

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape

    @classmethod
    def from_blocked(cls, blocked: np.ndarray, resolution: float = 1.0) -> CostGrid:
        """Blocked cells lethal, the rest free: no inflation (for small hand-made maps)."""
        blocked = np.asarray(blocked, dtype=bool)
        costs = np.where(blocked, LETHAL_OBSTACLE, FREE_SPACE).astype(np.uint8)
        return cls(costs, OccupancyGrid.from_blocked(blocked, resolution=resolution))


def inflation_cost(distance_m: np.ndarray, inscribed_radius: float, cost_scaling_factor: float) -> np.ndarray:
    """costmap_2d's inflation cost of a cell at ``distance_m`` from the nearest lethal cell.

    0 m: lethal (254); up to the inscribed radius: 253; beyond it
    ``int(252 * exp(-cost_scaling_factor * (d - inscribed_radius)))``, truncated as costmap_2d's
    cast to unsigned char does.
    """
    d = np.asarray(distance_m, dtype=float)
    # cells within the inscribed radius cost 253 below whatever the decay says; clipping their
    # exponent at 0 keeps a large radius from overflowing exp() for them
    beyond = np.maximum(d - inscribed_radius, 0.0)
    decay = np.floor((INSCRIBED_INFLATED_OBSTACLE - 1) * np.exp(-cost_scaling_factor * beyond))
    cost = np.where(d <= inscribed_radius + 1e-9, INSCRIBED_INFLATED_OBSTACLE, decay)
    return np.where(d == 0, LETHAL_OBSTACLE, cost).astype(np.uint8)


def inflate_lethal(
    lethal: np.ndarray,
    resolution: float,
    inscribed_radius: float,
    inflation_radius: float,
    cost_scaling_factor: float,
) -> np.ndarray:
    """costmap_2d's inflation of the ``lethal`` cells of a grid of ``resolution`` m cells.

    Lethal cells cost 254; every other cell whose centre lies within ``ceil(inflation_radius /
    resolution)`` cells of a lethal cell centre gets :func:`inflation_cost` of that centre-to-centre
    distance (costmap_2d reaches whole cells, then evaluates the decay at the true distance); the
    rest cost 0. Returns a new uint8 array.
    """
    costs = np.full(lethal.shape, FREE_SPACE, np.uint8)
    if lethal.any():
        distance = ndimage.distance_transform_edt(~lethal, sampling=resolution)
        reach = math.ceil(inflation_radius / resolution - 1e-9) * resolution
        near = distance <= reach + 1e-9
        costs[near] = inflation_cost(distance[near], inscribed_radius, cost_scaling_factor)
    return costs


def make_cost_grid(
    grid: OccupancyGrid,
    resolution: float = 0.1,
    inscribed_radius: float = 0.25,
    inflation_radius: float = 0.55,
    cost_scaling_factor: float = 10.0,
    unknown_is_blocked: bool = True,
) -> CostGrid:
    """A costmap_2d-style cost grid of ``grid`` resampled to ``resolution``.

    Occupied cells are lethal (254). Every other known cell whose centre lies within
    ``inflation_radius`` of a lethal cell centre gets costmap_2d's inflation cost
    (:func:`inflation_cost`): 253 within ``inscribed_radius``, exponential decay beyond. Like
    costmap_2d's inflation layer, a cell is inflated out to ``ceil(inflation_radius /
    resolution)`` cells and the decay is evaluated at the centre-to-centre distance.

    Unknown cells are lethal when ``unknown_is_blocked`` (so that every planner sees the same
    blocked cells as the binary planning grid), else 255 (NO_INFORMATION).

    Raises:
        GridError: a radius or factor that is negative or not finite, or an inflation radius below
            the inscribed radius.
    """
    for name, value in (
        ("inscribed_radius", inscribed_radius),
        ("inflation_radius", inflation_radius),
        ("cost_scaling_factor", cost_scaling_factor),
    ):
        if not math.isfinite(value) or value < 0:
            raise GridError(f"{name} must be a non-negative number, got {value}")
    if inflation_radius < inscribed_radius:
        raise GridError(
            f"inflation_radius {inflation_radius:g} m must be at least the inscribed radius "
            f"{inscribed_radius:g} m"
        )
    coarse = resample(grid, resolution)
    lethal = coarse.occupied | (coarse.unknown if unknown_is_blocked else False)
    costs = inflate_lethal(lethal, coarse.resolution, inscribed_radius, inflation_radius, cost_scaling_factor)
    if not unknown_is_blocked:
        costs[coarse.unknown] = NO_INFORMATION
    cells = np.where(
        coarse.unknown, UNKNOWN, np.where(costs >= INSCRIBED_INFLATED_OBSTACLE, OCCUPIED, FREE)
    ).astype(np.uint8)
    binary = coarse.with_cells(cells)
    return CostGrid(costs, binary, inscribed_radius, inflation_radius, cost_scaling_factor)


# -- operations on a planning grid during a drive ---------------------------------------------


def cells_to_waypoints(costmap: OccupancyGrid, cells: np.ndarray, start: Pose2D, goal: Pose2D) -> np.ndarray:
    """World waypoints of a cell path: the exact start and goal at the ends, cell centres between."""
    pts = costmap.cells_to_world(cells)
    if len(pts):
        pts[0] = (start.x, start.y)
        pts[-1] = (goal.x, goal.y)
    return pts


def nearest_free_cell(blocked: np.ndarray, cell: tuple[int, int], max_cells: int) -> tuple[int, int] | None:
    """The free cell nearest to ``cell`` (itself if free) within ``max_cells``, or None.

    After backing off, the robot may stand inside the inflated band of the obstacle it stopped
    for; like ROS planners given a start in the inflation, start from the nearest free cell.
    """
    r, c = cell
    h, w = blocked.shape
    best, best_d = None, math.inf
    for dr in range(-max_cells, max_cells + 1):
        for dc in range(-max_cells, max_cells + 1):
            rr, cc = r + dr, c + dc
            if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc]:
                d = dr * dr + dc * dc
                if d < best_d:
                    best, best_d = (rr, cc), d
    return best

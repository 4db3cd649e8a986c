"""Ground truth: a world rasterised into an OccupancyGrid of what is really there.

A cell is occupied when its square overlaps a solid by more than a touch (exact separating-axis
test for convex pieces, exact square-disc test for cylinders), so thin walls are never missed and a
wall face lying exactly on a cell edge does not bleed into the neighbouring cell. Nothing is
unknown: this is the map a perfect mapper would publish, used to judge mapping and to plan on the
true world for comparison.
"""

from __future__ import annotations

import math

import numpy as np

from tnapf_sim.grid.occupancy import FREE, OCCUPIED, OccupancyGrid
from tnapf_sim.world.geometry import ConvexPiece, DiscPiece
from tnapf_sim.world.spec import WorldSpec

_TOUCH = 1e-9


def rasterize(world: WorldSpec, resolution: float = 0.05, margin: float = 0.0) -> OccupancyGrid:
    """Rasterise ``world`` at ``resolution`` m per cell over its bounds grown by ``margin`` m."""
    if not math.isfinite(resolution) or resolution <= 0:
        raise ValueError(f"resolution must be a positive number of metres, got {resolution}")
    if not math.isfinite(margin) or margin < 0:
        raise ValueError(f"margin must be a non-negative number of metres, got {margin}")
    b = world.bounds
    x0, y0 = b.xmin - margin, b.ymin - margin
    width = max(1, math.ceil((b.width + 2 * margin) / resolution - 1e-9))
    height = max(1, math.ceil((b.height + 2 * margin) / resolution - 1e-9))
    return _rasterize(world, resolution, x0, y0, width, height)


def rasterize_like(world: WorldSpec, template: OccupancyGrid) -> OccupancyGrid:
    """Ground truth on exactly the cells of ``template`` (for comparing a built map cell by cell)."""
    if template.origin[2] != 0.0:
        raise ValueError("ground truth can only be rasterised on an unrotated grid (origin yaw 0)")
    return _rasterize(
        world, template.resolution, template.origin[0], template.origin[1], template.width, template.height
    )


def _rasterize(
    world: WorldSpec, resolution: float, x0: float, y0: float, width: int, height: int
) -> OccupancyGrid:
    occupied = np.zeros((height, width), dtype=bool)
    half = resolution / 2.0
    for piece in world.pieces:
        px0, py0, px1, py1 = piece.bounds()
        c0 = max(0, math.floor((px0 - x0) / resolution))
        c1 = min(width - 1, math.floor((px1 - x0) / resolution))
        r0 = max(0, math.floor((py0 - y0) / resolution))
        r1 = min(height - 1, math.floor((py1 - y0) / resolution))
        if c0 > c1 or r0 > r1:
            continue
        cols = np.arange(c0, c1 + 1)
        rows = np.arange(r0, r1 + 1)
        cx = x0 + (cols + 0.5) * resolution
        cy = y0 + (rows + 0.5) * resolution
        gx, gy = np.meshgrid(cx, cy)
        if isinstance(piece, DiscPiece):
            hit = _square_overlaps_disc(gx, gy, half, piece)
        else:
            hit = _square_overlaps_convex(gx, gy, half, piece)
        occupied[r0 : r1 + 1, c0 : c1 + 1] |= hit
    cells = np.where(occupied, OCCUPIED, FREE).astype(np.uint8)
    return OccupancyGrid(cells, resolution, (x0, y0, 0.0))


def _square_overlaps_disc(gx: np.ndarray, gy: np.ndarray, half: float, disc: DiscPiece) -> np.ndarray:
    dx = np.maximum(np.abs(gx - disc.center[0]) - half, 0.0)
    dy = np.maximum(np.abs(gy - disc.center[1]) - half, 0.0)
    return dx * dx + dy * dy < (disc.radius - _TOUCH) ** 2


def _square_overlaps_convex(gx: np.ndarray, gy: np.ndarray, half: float, piece: ConvexPiece) -> np.ndarray:
    v = piece.vertices
    hit = np.ones(gx.shape, dtype=bool)
    # separating axes: the square's own two, then each polygon edge normal
    for axis_values, lo, hi in ((gx, v[:, 0].min(), v[:, 0].max()), (gy, v[:, 1].min(), v[:, 1].max())):
        hit &= (axis_values - half < hi - _TOUCH) & (axis_values + half > lo + _TOUCH)
    edges = np.roll(v, -1, axis=0) - v
    for ex, ey in edges:
        nx, ny = -ey, ex
        norm = math.hypot(nx, ny)
        nx, ny = nx / norm, ny / norm
        proj = v[:, 0] * nx + v[:, 1] * ny
        centre = gx * nx + gy * ny
        reach = half * (abs(nx) + abs(ny))
        hit &= (centre - reach < proj.max() - _TOUCH) & (centre + reach > proj.min() + _TOUCH)
    return hit

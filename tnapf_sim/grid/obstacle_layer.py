"""What the robot sees that its map does not know, kept as a costmap's obstacle layer keeps it.

Each scan marks the cells where beams end, if the map does not already explain the return (it
ends farther than ``explained_m`` from every mapped obstacle), and clears the cells each beam
passed through on its way, as costmap_2d's and Nav2's obstacle layers do by ray tracing. Mapped
obstacles are never cleared (they are the static layer's); a box that leaves is cleared by the
first beams that pass where it stood. The planner sees the static blocked cells together with the
marks grown by the inflation radius.

The scans given to it (and to the collision monitor) are first passed through
:func:`speckle_filter`.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from numba import njit
from scipy import ndimage

from tnapf_sim.grid import KERNEL_SOURCES
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.kernel_cache import key_cache_on_content
from tnapf_sim.types import Pose2D, Scan

# keyed on the content of the grid package's kernel files (see KERNEL_SOURCES)
key_cache_on_content(Path(__file__).resolve().parent, KERNEL_SOURCES)


@njit(cache=True)
def _trace(marks, x0, y0, res, px, py, ends_x, ends_y, hit, mark_ok, clear_ok):
    """Clear each beam's cells from the robot to just short of its end, then mark the ends;
    returns whether any cell changed."""
    h, w = marks.shape
    changed = False
    r0 = int(math.floor((py - y0) / res))
    c0 = int(math.floor((px - x0) / res))
    for i in range(ends_x.shape[0]):
        if not clear_ok[i]:
            continue
        r1 = int(math.floor((ends_y[i] - y0) / res))
        c1 = int(math.floor((ends_x[i] - x0) / res))
        dr = abs(r1 - r0)
        dc = abs(c1 - c0)
        sr = 1 if r1 > r0 else -1
        sc = 1 if c1 > c0 else -1
        err = dc - dr
        r, c = r0, c0
        for _ in range(dr + dc + 1):  # Bresenham; every step moves one cell, so this bounds it
            if r == r1 and c == c1:
                break
            if 0 <= r < h and 0 <= c < w and marks[r, c]:
                marks[r, c] = False
                changed = True
            e2 = 2 * err
            if e2 > -dr:
                err -= dr
                c += sc
            if e2 < dc:
                err += dc
                r += sr
    for i in range(ends_x.shape[0]):
        if hit[i] and mark_ok[i]:
            r = int(math.floor((ends_y[i] - y0) / res))
            c = int(math.floor((ends_x[i] - x0) / res))
            if 0 <= r < h and 0 <= c < w and not marks[r, c]:
                marks[r, c] = True
                changed = True
    return changed


def speckle_filter(scan: Scan, max_difference: float) -> Scan:
    """``scan`` without its lone returns, as laser_filters' ScanSpeckleFilter (distance mode, a
    window of one beam each side) does: a return stays only if a neighbouring beam's return is
    within ``max_difference`` (m) of it. A solid is seen by consecutive beams (a 0.2 m box at
    2.5 m by four), a grain of dust or a false echo by one. Without it, 2 % of false returns
    (seven a scan) kept the corridor's planner blocked until its recoveries ran out.
    """
    r = np.where(scan.valid, scan.ranges, np.nan)
    with np.errstate(invalid="ignore"):
        near = (np.abs(r - np.roll(r, 1)) <= max_difference) | (np.abs(r - np.roll(r, -1)) <= max_difference)
    keep = scan.valid & near
    if keep.all() or not scan.valid.any():
        return scan
    ranges = np.where(keep | ~scan.valid, scan.ranges, np.nan)
    return replace(scan, ranges=ranges, valid=keep)


class ObstacleLayer:
    """Marks and clears, on the planning grid, what the scans show beyond the static map.

    Args:
        costmap: the planning grid (its geometry; unrotated).
        static_blocked: the planning grid's blocked cells (mapped obstacles, inflated).
        inflation_radius: how far a marked cell blocks around it (m).
        explained: distance (m) from any point to the nearest mapped obstacle, as a function of
            arrays x, y (the localiser's likelihood field does this).
        obstacle_range: returns farther than this are not marked (m; Nav2's default 2.5).
        raytrace_range: beams clear at most this far (m; Nav2's default 3.0).
        explained_m: a return this close to a mapped obstacle is the map's, not a new obstacle.
    """

    def __init__(
        self,
        costmap: OccupancyGrid,
        static_blocked: np.ndarray,
        inflation_radius: float,
        explained,
        obstacle_range: float = 2.5,
        raytrace_range: float = 3.0,
        explained_m: float = 0.15,
    ) -> None:
        if costmap.origin[2] != 0.0:
            raise ValueError("the obstacle layer needs an unrotated planning grid")
        self.costmap = costmap
        self.static_blocked = static_blocked
        self.explained = explained
        self.obstacle_range = obstacle_range
        self.raytrace_range = raytrace_range
        self.explained_m = explained_m
        self.marks = np.zeros(costmap.shape, dtype=bool)
        k = int(math.ceil(inflation_radius / costmap.resolution))
        dr, dc = np.mgrid[-k : k + 1, -k : k + 1]
        # a mark stands for a return anywhere in its cell: grow by the radius plus half a cell
        self._disc = np.hypot(dr, dc) * costmap.resolution <= inflation_radius + costmap.resolution / 2
        self.blocked = static_blocked.copy()

    def update(self, scan: Scan, pose: Pose2D) -> bool:
        """Mark and clear with one scan taken at ``pose`` (the estimate); whether the blocked
        cells changed."""
        valid = scan.valid
        if not valid.any():
            return False
        ranges = scan.ranges[valid]
        a = pose.yaw + scan.angles[valid]
        trace = np.minimum(ranges, self.raytrace_range)
        ex = pose.x + trace * np.cos(a)
        ey = pose.y + trace * np.sin(a)
        hit = ranges <= self.obstacle_range
        new = hit & (self.explained(ex, ey) > self.explained_m)
        g = self.costmap
        changed = _trace(
            self.marks, g.origin[0], g.origin[1], g.resolution, pose.x, pose.y,
            np.ascontiguousarray(ex), np.ascontiguousarray(ey), hit, new, np.ones(len(ex), dtype=np.bool_),
        )  # fmt: skip
        if changed:
            self._grow()
        return changed

    def force_marks(self, scan: Scan, pose: Pose2D, reach: float) -> None:
        """Mark every return within ``reach`` of the robot, explained by the map or not (what
        stopped the robot must not be planned through again)."""
        valid = scan.valid & (scan.ranges <= reach)
        if not valid.any():
            return
        a = pose.yaw + scan.angles[valid]
        x = pose.x + scan.ranges[valid] * np.cos(a)
        y = pose.y + scan.ranges[valid] * np.sin(a)
        g = self.costmap
        for xi, yi in zip(x, y, strict=True):
            r, c = g.world_to_cell(xi, yi)
            if g.contains(r, c):
                self.marks[r, c] = True
        self._grow()

    def distance_to_marks(self, xs: np.ndarray, ys: np.ndarray, reach: float) -> np.ndarray:
        """Distance (m) from each point to the centre of the nearest marked cell, looked for within
        ``reach`` (inf beyond it)."""
        g = self.costmap
        out = np.full(len(xs), np.inf)
        if not self.marks.any():
            return out
        k = int(math.ceil(reach / g.resolution)) + 1
        h, w = self.marks.shape
        for i, (x, y) in enumerate(zip(xs, ys, strict=True)):
            r, c = g.world_to_cell(x, y)
            r0, r1, c0, c1 = max(r - k, 0), min(r + k + 1, h), max(c - k, 0), min(c + k + 1, w)
            if r0 >= r1 or c0 >= c1:
                continue
            rows, cols = np.nonzero(self.marks[r0:r1, c0:c1])
            if len(rows):
                centres = g.cells_to_world(np.column_stack((rows + r0, cols + c0)))
                out[i] = float(np.min(np.hypot(centres[:, 0] - x, centres[:, 1] - y)))
        return out

    def clear(self) -> bool:
        """Forget every mark (the clear-costmap recovery); whether there were any."""
        had = bool(self.marks.any())
        self.marks[:] = False
        self._grow()
        return had

    def _grow(self) -> None:
        grown = ndimage.binary_dilation(self.marks, structure=self._disc) if self.marks.any() else self.marks
        self.blocked = self.static_blocked | grown

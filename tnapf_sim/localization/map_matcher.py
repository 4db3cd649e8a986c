"""Localisation on a known map: wheel odometry corrected by matching each scan to the map.

This takes the place AMCL has on the TurtleBot. The map's occupied cells become a likelihood field
(the distance from any point to the nearest obstacle, interpolated between the field's cell
centres); each scan's beam ends are scored by ``exp(-d^2 / (2 sigma^2))`` and the pose predicted by
odometry is refined by a hill climb like gmapping's. A match that explains too few beams is
rejected and the odometry prediction kept, so a scan of something the map does not know cannot
throw the estimate.

The obstacles are where the map saw them: each occupied cell's mean beam end when the map carries
them (gmapping-lite's maps do, ``OccupancyGrid.surface``), joined to its neighbours' and drawn on
cells ``surface_split`` times finer than the map's; the cell centres otherwise. A wall anywhere in
a 5 cm cell measured from the cell's centre is up to 2.5 cm off, and that was about a centimetre
of the drives' mean error (docs/navigation.md).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from tnapf_sim.config_tree import require_count, require_fraction, require_positive
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.localization.hill_climb import hill_climb
from tnapf_sim.types import Pose2D, Scan, wrap_angle


@dataclass(frozen=True)
class MatcherConfig:
    """Attributes:
    sigma: width (m) of the beam likelihood.
    max_range: beams longer than this (m) are not used (their error is largest).
    lstep / astep / iterations: hill-climb steps (m / rad) and how many step sizes the climb
        tries (6: lstep down to lstep / 32, the same as gmapping-lite's iterations 5).
    min_inlier_fraction: share of used beams that must end within 2 sigma of an obstacle at the
        matched pose for the match to be accepted.
    max_correction: largest jump (m) from the odometry prediction a match may make.
    lost_after: this many rejected scans in a row and the localiser calls itself lost (the robot
        was carried away, or the map no longer explains what it sees).
    relocalize_step / relocalize_yaws: the global search's grid: positions this far apart (m) on
        the map's free space where the robot fits, and this many headings at each.
    relocalize_min_inliers: share of beams a global match must explain to be accepted.
    relocalize_margin: a global match is refused as ambiguous when another pose more than 0.5 m
        or 30 degrees away reaches this share of its beam likelihood (a symmetric place).
    surface_split: the field is measured from the map's surface (each occupied cell's mean beam
        end, joined to its occupied neighbours') on cells this many times finer than the map's;
        fewer on a map so large that the field would pass 2^24 cells. 1, or a map without
        surface points (a ROS map file from elsewhere), measures from the cell centres.
    """

    sigma: float = 0.05
    max_range: float = 8.0
    lstep: float = 0.05
    astep: float = 0.05
    iterations: int = 6
    min_inlier_fraction: float = 0.5
    max_correction: float = 0.3
    lost_after: int = 3
    relocalize_step: float = 0.2
    relocalize_yaws: int = 36
    relocalize_min_inliers: float = 0.8
    relocalize_margin: float = 0.95
    surface_split: int = 5

    def __post_init__(self) -> None:
        require_positive(
            "matcher", self, "sigma", "max_range", "lstep", "astep", "max_correction", "relocalize_step"
        )
        require_count("matcher", self, "iterations", "lost_after", "surface_split")
        require_count("matcher", self, "relocalize_yaws", minimum=4)
        require_fraction(
            "matcher", self, "min_inlier_fraction", "relocalize_min_inliers", "relocalize_margin"
        )


@njit(cache=True)
def _field_distance(field, x0, y0, res, x, y):
    """Bilinear interpolation of the distance field between cell centres (clamped at the border)."""
    h, w = field.shape
    gx = (x - x0) / res - 0.5
    gy = (y - y0) / res - 0.5
    c0 = int(math.floor(gx))
    r0 = int(math.floor(gy))
    fx = gx - c0
    fy = gy - r0
    c0 = min(max(c0, 0), w - 2)
    r0 = min(max(r0, 0), h - 2)
    fx = min(max(fx, 0.0), 1.0)
    fy = min(max(fy, 0.0), 1.0)
    a = field[r0, c0] * (1 - fx) + field[r0, c0 + 1] * fx
    b = field[r0 + 1, c0] * (1 - fx) + field[r0 + 1, c0 + 1] * fx
    return a * (1 - fy) + b * fy


@njit(cache=True)
def _score(px, py, pa, field, x0, y0, res, ranges, angles, inv2s2, inlier_d):
    """The summed beam likelihood of a pose, and how many beams end within ``inlier_d`` of an obstacle."""
    s = 0.0
    inliers = 0
    for i in range(ranges.shape[0]):
        a = pa + angles[i]
        d = _field_distance(field, x0, y0, res, px + ranges[i] * math.cos(a), py + ranges[i] * math.sin(a))
        s += math.exp(-d * d * inv2s2)
        if d <= inlier_d:
            inliers += 1
    return s, inliers


@njit(cache=True)
def _match(field, x0, y0, res, px, py, pa, ranges, angles, inv2s2, inlier_d, lstep, astep, iterations):
    args = (field, x0, y0, res, ranges, angles, inv2s2, inlier_d)
    x, y, a = hill_climb(_score, args, px, py, pa, lstep, astep, iterations)
    return x, y, a, _score(x, y, a, *args)[1]


@njit(cache=True)
def _distances(field, x0, y0, res, xs, ys):
    out = np.empty(xs.shape[0])
    for i in range(xs.shape[0]):
        out[i] = _field_distance(field, x0, y0, res, xs[i], ys[i])
    return out


@njit(cache=True)
def _strict_score(px, py, pa, field, x0, y0, res, ranges, angles, inv2s2):
    """The beam likelihood with beams that end off the map counting nothing: far from the pose
    being refined the clamped field would reward a scan for pointing out of the map."""
    h, w = field.shape
    s = 0.0
    for i in range(ranges.shape[0]):
        a = pa + angles[i]
        x = px + ranges[i] * math.cos(a)
        y = py + ranges[i] * math.sin(a)
        if x < x0 or y < y0 or x >= x0 + w * res or y >= y0 + h * res:
            continue
        d = _field_distance(field, x0, y0, res, x, y)
        s += math.exp(-d * d * inv2s2)
    return s


@njit(cache=True)
def _global_search(field, x0, y0, res, xs, ys, yaws, ranges, angles, inv2s2, keep):
    """The ``keep`` best (x, y, yaw) of every candidate position and heading, by beam likelihood."""
    n = xs.shape[0] * yaws.shape[0]
    scores = np.empty(n)
    for i in range(xs.shape[0]):
        for k in range(yaws.shape[0]):
            scores[i * yaws.shape[0] + k] = _strict_score(
                xs[i], ys[i], yaws[k], field, x0, y0, res, ranges, angles, inv2s2
            )
    order = np.argsort(-scores)[:keep]
    out = np.empty((order.shape[0], 3))
    for j in range(order.shape[0]):
        out[j, 0] = xs[order[j] // yaws.shape[0]]
        out[j, 1] = ys[order[j] // yaws.shape[0]]
        out[j, 2] = yaws[order[j] % yaws.shape[0]]
    return out


#: The most cells a field measured from surface points may have (128 MiB of float64 kept, about
#: four times that while the distance transform runs); a larger map gets a coarser split.
_FIELD_CELLS = 1 << 24
#: Fields already made, per map and split: the drives of a run share one map.
_FIELDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def likelihood_field(grid: OccupancyGrid, split: int) -> tuple[np.ndarray, float]:
    """(distance to the nearest obstacle at each field cell's centre, the field's cell size): from
    ``grid``'s surface (:func:`_surface_raster`) on cells ``split`` times finer (fewer past
    ``_FIELD_CELLS``), or from its occupied cells' centres when ``split`` is 1 or the grid has no
    surface points. The field shares the grid's origin."""
    h, w = grid.shape
    if grid.surface is not None:
        split = min(split, max(1, math.isqrt(_FIELD_CELLS // (h * w))))
    else:
        split = 1
    kept = _FIELDS.setdefault(grid, {})
    if split not in kept:
        res = grid.resolution
        occupied = grid.occupied
        if split == 1:
            points = occupied
        else:
            points = _surface_raster(occupied, grid.surface / res, split)
        # shared by every localiser on this map, so never written; left writeable all the same,
        # as a read-only array is another type to the compiled kernels (compiled and shipped again)
        field = np.ascontiguousarray(ndimage.distance_transform_edt(~points, sampling=res / split))
        kept[split] = (field, res / split)
    return kept[split]


def _surface_raster(occupied: np.ndarray, offset: np.ndarray, split: int) -> np.ndarray:
    """The fine cells (``split`` per cell a side) on the surface: each occupied cell's mean beam
    end (``offset`` from its centre, in cells; NaN: the centre) joined by a straight line to each
    occupied neighbour's. Points alone, one every cell along a wall, leave the field up to half a
    cell off between them; the lines keep it within the fine cells' half. (In 15 drives the two
    localised alike; the lines are the surface as the map saw it.)"""
    h, w = occupied.shape
    idx = np.full((h, w), -1, dtype=np.int64)
    rows, cols = np.nonzero(occupied)
    idx[rows, cols] = np.arange(rows.size)
    off = offset[rows, cols].astype(np.float64)
    off[~np.isfinite(off)] = 0.0
    # in fine cells, kept inside the point's own cell (an offset of half a cell is on its border)
    hi = split * (1.0 - 1e-9)
    px = cols * split + np.clip((0.5 + off[:, 0]) * split, 0.0, hi)
    py = rows * split + np.clip((0.5 + off[:, 1]) * split, 0.0, hi)
    raster = np.zeros((h * split, w * split), dtype=bool)
    raster[py.astype(np.int64), px.astype(np.int64)] = True
    # a link is at most 2 * sqrt(2) cells long: 8 * split samples, about 3 a fine cell it crosses
    t = np.linspace(0.0, 1.0, 8 * split + 1)[1:-1, None]
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r2, c2 = rows + dr, cols + dc
        inside = (r2 < h) & (c2 >= 0) & (c2 < w)
        a = np.nonzero(inside)[0]
        b = idx[r2[a], c2[a]]
        a, b = a[b >= 0], b[b >= 0]
        xs = px[a] + t * (px[b] - px[a])
        ys = py[a] + t * (py[b] - py[a])
        raster[ys.astype(np.int64).ravel(), xs.astype(np.int64).ravel()] = True
    return raster


class MapLocalizer:
    """Keeps a pose estimate in the map frame from odometry and scans.

    Call :meth:`reset` once with the initial pose, :meth:`predict` with each new odometry pose
    (dead reckoning since the last correction) and :meth:`correct` with each scan.
    """

    def __init__(self, grid: OccupancyGrid, config: MatcherConfig | None = None) -> None:
        if grid.origin[2] != 0.0:
            raise ValueError("the localisation map must be unrotated (origin yaw 0)")
        self.config = config or MatcherConfig()
        self.grid = grid
        if not grid.occupied.any():
            raise ValueError("the localisation map has no obstacles to match scans against")
        self.field, self.field_resolution = likelihood_field(grid, self.config.surface_split)
        self.estimate = Pose2D(0.0, 0.0, 0.0)
        self._odom = Pose2D(0.0, 0.0, 0.0)
        self.corrections = 0
        self.rejections = 0
        self.rejected_in_a_row = 0
        self.relocalizations = 0
        self._candidates: tuple[np.ndarray, np.ndarray] | None = None

    def distance_to_map(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Distance (m) from each point to the nearest obstacle of the map."""
        g = self.grid
        return _distances(
            self.field, g.origin[0], g.origin[1], self.field_resolution,
            np.ascontiguousarray(xs, dtype=np.float64), np.ascontiguousarray(ys, dtype=np.float64),
        )  # fmt: skip

    @property
    def lost(self) -> bool:
        """Whether the last ``lost_after`` scans were all rejected: the estimate cannot be trusted."""
        return self.rejected_in_a_row >= self.config.lost_after

    def reset(self, pose: Pose2D, odom: Pose2D) -> None:
        self.estimate = pose
        self._odom = odom
        self.rejected_in_a_row = 0

    def relocalize(self, scan: Scan, odom: Pose2D, robot_radius: float) -> Pose2D | None:
        """Find the robot on the whole map from one scan, as AMCL's global localisation does.

        Every free position of a ``relocalize_step`` grid where the robot fits, at
        ``relocalize_yaws`` headings, is scored with a wide beam likelihood; the best few are
        refined by the hill climb, wide then narrow. The best is taken when it explains
        ``relocalize_min_inliers`` of the beams and no distinct pose comes close
        (``relocalize_margin``). Returns the new estimate (and resets to it), or None.
        """
        cfg = self.config
        use = scan.valid & (scan.ranges <= cfg.max_range)
        if use.sum() < 20:
            return None
        ranges = np.ascontiguousarray(scan.ranges[use], dtype=np.float64)
        angles = np.ascontiguousarray(scan.angles[use], dtype=np.float64)
        xs, ys = self._relocalize_candidates(robot_radius)
        if xs.size == 0:
            return None
        g = self.grid
        yaws = -math.pi + 2 * math.pi * np.arange(cfg.relocalize_yaws) / cfg.relocalize_yaws
        coarse = 2.0 * cfg.relocalize_step
        sub = slice(None, None, max(1, len(ranges) // 90))  # a quarter of the beams is enough to rank
        best = _global_search(
            self.field, g.origin[0], g.origin[1], self.field_resolution, xs, ys, yaws, ranges[sub],
            angles[sub], 1.0 / (2 * coarse**2), 24,
        )  # fmt: skip
        refined = []
        narrow = 1.0 / (2 * cfg.sigma**2)
        for x, y, a in best:
            for inv2s2, lstep, astep in (
                (1.0 / (2 * (coarse / 2) ** 2), cfg.relocalize_step / 2, math.pi / cfg.relocalize_yaws),
                (narrow, cfg.lstep, cfg.astep),
            ):
                x, y, a, inliers = _match(
                    self.field, g.origin[0], g.origin[1], self.field_resolution, x, y, a, ranges, angles,
                    inv2s2, 2 * cfg.sigma, lstep, astep, cfg.iterations,
                )  # fmt: skip
            r, c = g.world_to_cell(x, y)
            clear = self.distance_to_map(np.array([x]), np.array([y]))[0]
            if not (g.contains(r, c) and g.free[r, c] and clear >= 0.5 * robot_radius):
                continue  # climbed off the map's free space, where nothing is known
            likelihood = _strict_score(x, y, a, self.field, g.origin[0], g.origin[1], self.field_resolution,
                                       ranges, angles, narrow)  # fmt: skip
            refined.append((likelihood, inliers / len(ranges), x, y, wrap_angle(a)))
        if not refined:
            return None
        refined.sort(reverse=True)
        likelihood, share, x, y, a = refined[0]
        if share < cfg.relocalize_min_inliers:
            return None
        for other, _, ox, oy, oa in refined[1:]:
            far = math.hypot(ox - x, oy - y) > 0.5 or abs(wrap_angle(oa - a)) > math.radians(30)
            if far and other >= cfg.relocalize_margin * likelihood:
                return None  # two places explain the scan alike: do not guess
        self.reset(Pose2D(x, y, a), odom)
        self.relocalizations += 1
        return self.estimate

    def _relocalize_candidates(self, robot_radius: float) -> tuple[np.ndarray, np.ndarray]:
        if self._candidates is None:
            g = self.grid
            step = max(1, round(self.config.relocalize_step / g.resolution))
            rows, cols = np.nonzero(g.free[::step, ::step])
            xy = g.cells_to_world(np.column_stack((rows * step, cols * step)))
            fits = self.distance_to_map(xy[:, 0], xy[:, 1]) >= robot_radius
            self._candidates = (np.ascontiguousarray(xy[fits, 0]), np.ascontiguousarray(xy[fits, 1]))
        return self._candidates

    def predict(self, odom: Pose2D) -> Pose2D:
        """The estimate moved by the odometry increment since the last call."""
        self.estimate = self.estimate.compose(odom.relative_to(self._odom))
        self._odom = odom
        return self.estimate

    def correct(self, scan: Scan, odom: Pose2D) -> Pose2D:
        """Predict to ``odom``, then refine the pose by matching ``scan`` to the map."""
        cfg = self.config
        pred = self.predict(odom)
        use = scan.valid & (scan.ranges <= cfg.max_range)
        if use.sum() < 20:
            self.rejections += 1
            self.rejected_in_a_row += 1
            return pred
        ranges = np.ascontiguousarray(scan.ranges[use], dtype=np.float64)
        angles = np.ascontiguousarray(scan.angles[use], dtype=np.float64)
        g = self.grid
        x, y, a, inliers = _match(
            self.field, g.origin[0], g.origin[1], self.field_resolution, pred.x, pred.y, pred.yaw, ranges,
            angles, 1.0 / (2 * cfg.sigma**2), 2 * cfg.sigma, cfg.lstep, cfg.astep, cfg.iterations,
        )  # fmt: skip
        if (
            inliers < cfg.min_inlier_fraction * len(ranges)
            or math.hypot(x - pred.x, y - pred.y) > cfg.max_correction
        ):
            self.rejections += 1
            self.rejected_in_a_row += 1
            return pred
        self.estimate = Pose2D(x, y, wrap_angle(a))
        self.corrections += 1
        self.rejected_in_a_row = 0
        return self.estimate

"""Localisation on a known map: wheel odometry corrected by matching each scan to the map.

This takes the place AMCL has on the TurtleBot. The map's occupied cells become a likelihood field
(the distance from any point to the nearest obstacle, interpolated between cell centres); each
scan's beam ends are scored by ``exp(-d^2 / (2 sigma^2))`` and the pose predicted by odometry is
refined by a hill climb like gmapping's. A match that explains too few beams is rejected and the
odometry prediction kept, so a scan of something the map does not know cannot throw the estimate.
"""

from __future__ import annotations

import math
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
    lstep / astep / iterations: hill-climb steps (m / rad) and how many halvings.
    min_inlier_fraction: share of used beams that must end within 2 sigma of an obstacle at the
        matched pose for the match to be accepted.
    max_correction: largest jump (m) from the odometry prediction a match may make.
    """

    sigma: float = 0.05
    max_range: float = 8.0
    lstep: float = 0.05
    astep: float = 0.05
    iterations: int = 6
    min_inlier_fraction: float = 0.5
    max_correction: float = 0.3

    def __post_init__(self) -> None:
        require_positive("matcher", self, "sigma", "max_range", "lstep", "astep", "max_correction")
        require_count("matcher", self, "iterations")
        require_fraction("matcher", self, "min_inlier_fraction")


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
        occupied = grid.occupied
        if not occupied.any():
            raise ValueError("the localisation map has no obstacles to match scans against")
        self.field = np.ascontiguousarray(ndimage.distance_transform_edt(~occupied, sampling=grid.resolution))
        self.estimate = Pose2D(0.0, 0.0, 0.0)
        self._odom = Pose2D(0.0, 0.0, 0.0)
        self.corrections = 0
        self.rejections = 0

    def reset(self, pose: Pose2D, odom: Pose2D) -> None:
        self.estimate = pose
        self._odom = odom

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
            return pred
        ranges = np.ascontiguousarray(scan.ranges[use], dtype=np.float64)
        angles = np.ascontiguousarray(scan.angles[use], dtype=np.float64)
        g = self.grid
        x, y, a, inliers = _match(
            self.field, g.origin[0], g.origin[1], g.resolution, pred.x, pred.y, pred.yaw, ranges, angles,
            1.0 / (2 * cfg.sigma**2), 2 * cfg.sigma, cfg.lstep, cfg.astep, cfg.iterations,
        )  # fmt: skip
        if (
            inliers < cfg.min_inlier_fraction * len(ranges)
            or math.hypot(x - pred.x, y - pred.y) > cfg.max_correction
        ):
            self.rejections += 1
            return pred
        self.estimate = Pose2D(x, y, wrap_angle(a))
        self.corrections += 1
        return self.estimate

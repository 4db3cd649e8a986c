"""gmapping-lite: a Rao-Blackwellized particle filter for grid SLAM (after Grisetti et al. 2007).

Each particle carries a pose, its trajectory and its own log-odds map. On every scan the particles
move by the odometry increment through gmapping's sampled motion model; once the robot has
travelled ``linearUpdate`` or turned ``angularUpdate`` since the last update, each particle matches
the scan to its own map (gmapping's hill climb), takes the matched pose, is weighted by the match
likelihood (tempered as gmapping does), and integrates the scan into its map. The set is
resampled when Neff < resampleThreshold * N. The published map is rebuilt from the best
particle's trajectory and every scan used so far.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import tnapf_sim.slam._kernels as K
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.slam.config import GmappingConfig
from tnapf_sim.types import Pose2D, Scan


@dataclass(frozen=True)
class MapExtent:
    """The area the map covers (world frame, metres); cells are ``delta`` wide from (xmin, ymin)."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def __post_init__(self) -> None:
        if not (self.xmax > self.xmin and self.ymax > self.ymin):
            raise ValueError(f"map extent must have xmax > xmin and ymax > ymin, got {self}")


@dataclass(frozen=True)
class UpdateInfo:
    """What one call to :meth:`GmappingLite.process` did."""

    updated: bool
    resampled: bool = False
    neff: float = float("nan")
    matched_fraction: float = float("nan")
    best_index: int = -1


def _relative_motion(new: Pose2D, old: Pose2D) -> tuple[float, float, float]:
    """Odometry increment expressed in the old pose's frame (gmapping's absoluteDifference)."""
    d = new.relative_to(old)
    return d.x, d.y, d.yaw


class GmappingLite:
    """The filter. Feed it ``process(scan, odom_pose)``; read ``best_pose`` and ``publish()``.

    Args:
        config: filter parameters.
        extent: area the maps cover.
        initial_pose: pose of the robot at the first scan, in the map frame (the operator's
            initial pose; the map frame is thereby the world frame).
        seed: seeds the motion-model draws and the resampling.
    """

    def __init__(
        self, config: GmappingConfig, extent: MapExtent, initial_pose: Pose2D, seed: int = 0
    ) -> None:
        self.config = config
        res = config.delta
        self.x0 = math.floor(extent.xmin / res) * res
        self.y0 = math.floor(extent.ymin / res) * res
        width = math.ceil((extent.xmax - self.x0) / res - 1e-9)
        height = math.ceil((extent.ymax - self.y0) / res - 1e-9)
        n = config.particles
        self.maps = np.zeros((n, height, width), dtype=np.float32)
        self.hits = np.zeros((n, height, width, 3), dtype=np.float32)
        self._no_hits = np.zeros((0, 0, 3), dtype=np.float32)
        self.poses = np.tile(np.array([initial_pose.x, initial_pose.y, initial_pose.yaw]), (n, 1))
        self.log_weights = np.zeros(n)  # since the last resampling: drives Neff
        self.total_log_weights = np.zeros(n)  # carried through resampling: picks the best particle
        # trajectories as indices into a shared pose store: a resample copies index lists, not poses
        self._trajectories: list[list[int]] = [[] for _ in range(n)]
        self._pose_store: list[tuple[float, float, float]] = []
        self.scans: list[Scan] = []  # the scans the maps were built from, in order
        self.rng = np.random.default_rng(seed)
        self._last_odom: Pose2D | None = None
        self._travel = 0.0
        self._turn = 0.0
        self.updates = 0
        self.resamples = 0
        self._beam_cache: tuple[int, np.ndarray] | None = None

    # -- helpers --------------------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, int]:
        return self.maps.shape[1:]  # type: ignore[return-value]

    def _max_urange(self, scan: Scan) -> float:
        return self.config.maxUrange if self.config.maxUrange > 0 else scan.range_max

    def _beams(self, scan: Scan) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(ranges, angles, match mask, integration kinds) of a scan, per gmapping's conventions."""
        urange = self._max_urange(scan)
        ranges = np.where(np.isfinite(scan.ranges), scan.ranges, 0.0)
        hit = scan.valid & (scan.ranges <= urange)
        long_or_none = (scan.valid & (scan.ranges > urange)) | (scan.ranges == np.inf)
        kinds = np.zeros(len(scan), dtype=np.int64)
        kinds[hit] = 1
        kinds[long_or_none] = 2
        ranges = np.where(long_or_none, urange, ranges)
        use = hit.copy()
        if self.config.lskip > 0:
            skip = np.zeros(len(scan), dtype=bool)
            skip[:: self.config.lskip + 1] = True
            use &= skip
        return ranges.astype(np.float64), scan.angles.astype(np.float64), use, kinds

    def _integrate(self, logodds: np.ndarray, hits: np.ndarray, pose: np.ndarray, beams) -> None:
        cfg = self.config
        ranges, angles, _, kinds = beams
        K.integrate_scan(
            logodds, hits, self.x0, self.y0, cfg.delta, pose[0], pose[1], pose[2], ranges, angles, kinds,
            np.float32(cfg.l_occ), np.float32(cfg.l_free),
            np.float32(cfg.clamp_min), np.float32(cfg.clamp_max),
        )  # fmt: skip

    def _integrate_all(self, beams) -> None:
        cfg = self.config
        ranges, angles, _, kinds = beams
        K.integrate_particles(
            self.maps, self.hits, self.x0, self.y0, cfg.delta, self.poses, ranges, angles, kinds,
            np.float32(cfg.l_occ), np.float32(cfg.l_free),
            np.float32(cfg.clamp_min), np.float32(cfg.clamp_max),
        )  # fmt: skip

    def _sample_motion(self, dx: float, dy: float, dth: float) -> None:
        """Move every particle by the odometry increment with gmapping's motion noise."""
        cfg = self.config
        n = len(self.poses)
        sxy = 0.3 * cfg.srr
        z = self.rng.standard_normal((n, 3))
        nx = dx + z[:, 0] * (cfg.srr * abs(dx) + cfg.str * abs(dth) + sxy * abs(dy))
        ny = dy + z[:, 1] * (cfg.srr * abs(dy) + cfg.str * abs(dth) + sxy * abs(dx))
        nth = dth + z[:, 2] * (cfg.stt * abs(dth) + cfg.srt * math.hypot(dx, dy))
        c, s = np.cos(self.poses[:, 2]), np.sin(self.poses[:, 2])
        self.poses[:, 0] += c * nx - s * ny
        self.poses[:, 1] += s * nx + c * ny
        self.poses[:, 2] = (self.poses[:, 2] + nth + math.pi) % (2 * math.pi) - math.pi

    # -- the filter -----------------------------------------------------------------------------

    def process(self, scan: Scan, odom: Pose2D) -> UpdateInfo:
        """Take one scan with the odometry pose at which it was taken."""
        cfg = self.config
        if self._last_odom is None:
            # first scan: nothing to match against yet; every particle maps it from the start pose
            self._last_odom = odom
            self._integrate_all(self._beams(scan))
            self._record(scan)
            return UpdateInfo(True, neff=float(len(self.poses)), best_index=0)
        dx, dy, dth = _relative_motion(odom, self._last_odom)
        self._last_odom = odom
        if dx or dy or dth:
            self._sample_motion(dx, dy, dth)
        self._travel += math.hypot(dx, dy)
        self._turn += abs(dth)
        if self._travel < cfg.linearUpdate and self._turn < cfg.angularUpdate:
            return UpdateInfo(False)
        self._travel = 0.0
        self._turn = 0.0
        return self._update(scan)

    def _update(self, scan: Scan) -> UpdateInfo:
        cfg = self.config
        beams = self._beams(scan)
        ranges, angles, use, _ = beams
        n = len(self.poses)
        usable = int(use.sum())
        if usable:
            poses, loglik, matched = K.match_particles(
                self.maps, self.hits, self.x0, self.y0, cfg.delta, self.poses, ranges, angles, use,
                cfg.kernelSize, cfg.sigma, cfg.lsigma, np.float32(0.0), cfg.lstep, cfg.astep, cfg.iterations,
                cfg.minimumScore,
            )  # fmt: skip
            poses[:, 2] = (poses[:, 2] + math.pi) % (2 * math.pi) - math.pi
            self.poses = poses
        else:  # nothing to match (every beam dropped or out of range): odometry poses stand
            loglik = np.zeros(n)
            matched = np.zeros(n)
        self.log_weights += loglik
        self.total_log_weights += loglik
        weights = self._normalised_weights()
        neff = 1.0 / float(np.sum(weights**2))
        best = int(np.argmax(self.total_log_weights))
        frac = float(matched[best] / usable) if usable else 0.0
        self._integrate_all(beams)
        self._record(scan)
        resampled = neff < cfg.resampleThreshold * n
        if resampled:
            self._resample(weights)
        self.updates += 1
        return UpdateInfo(True, resampled, neff, frac, self.best_index)

    def _normalised_weights(self) -> np.ndarray:
        """gmapping's tempering: w ~ exp((l - l_max) / (ogain * N)), normalised."""
        gain = 1.0 / (self.config.ogain * len(self.log_weights))
        w = np.exp((self.log_weights - self.log_weights.max()) * gain)
        return w / w.sum()

    def _resample(self, weights: np.ndarray) -> None:
        """Low-variance (systematic) resampling; the chosen particles' maps are copied."""
        n = len(weights)
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.searchsorted(np.cumsum(weights), positions)
        idx = np.minimum(idx, n - 1)
        self.maps = self.maps[idx]  # fancy indexing copies: each survivor owns its map
        self.hits = self.hits[idx]
        self.poses = self.poses[idx].copy()
        self._trajectories = [list(self._trajectories[i]) for i in idx]
        self.log_weights = np.zeros(n)
        self.total_log_weights = self.total_log_weights[idx]
        self.resamples += 1

    def _record(self, scan: Scan) -> None:
        self.scans.append(scan)
        for i in range(len(self.poses)):
            self._pose_store.append(
                (float(self.poses[i, 0]), float(self.poses[i, 1]), float(self.poses[i, 2]))
            )
            self._trajectories[i].append(len(self._pose_store) - 1)

    # -- results --------------------------------------------------------------------------------

    @property
    def best_index(self) -> int:
        return int(np.argmax(self.total_log_weights))

    @property
    def best_pose(self) -> Pose2D:
        x, y, a = self.poses[self.best_index]
        return Pose2D(float(x), float(y), float(a))

    def trajectory(self, index: int | None = None) -> np.ndarray:
        """Poses ``(n_scans_used, 3)`` of one particle (the best by default) at each scan it mapped."""
        i = self.best_index if index is None else index
        return np.array([self._pose_store[k] for k in self._trajectories[i]])

    def logodds_map(self) -> np.ndarray:
        """The map rebuilt from the best particle's trajectory and every scan used."""
        logodds = np.zeros(self.shape, dtype=np.float32)
        for pose, scan in zip(self.trajectory(), self.scans, strict=True):
            self._integrate(logodds, self._no_hits, pose, self._beams(scan))
        return logodds

    def publish(self) -> OccupancyGrid:
        """The trinary map: occupied above occupied_thresh, free below free_thresh, else unknown."""
        cfg = self.config
        logodds = self.logodds_map()
        prob = 1.0 / (1.0 + np.exp(-logodds.astype(np.float64)))
        cells = np.full(self.shape, UNKNOWN, dtype=np.uint8)
        cells[prob > cfg.occupied_thresh] = OCCUPIED
        cells[prob < cfg.free_thresh] = FREE
        return OccupancyGrid(cells, cfg.delta, (self.x0, self.y0, 0.0))

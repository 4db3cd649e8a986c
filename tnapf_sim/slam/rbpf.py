"""gmapping-lite: a Rao-Blackwellized particle filter for grid SLAM (after Grisetti et al. 2007).

Each particle carries a pose, its trajectory and its own map (log-odds of every beam, or the
beams' end cells alone as slam_gmapping keeps them: ``particle_map``). The maps are tiled and the
tiles shared along the resampling ancestry, copied when a particle first writes one it shares (as
gmapping's patches are), so memory grows with the area explored, not with particles x map
area. On every scan the particles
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
from tnapf_sim.grid.obstacle_layer import speckle_filter
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.slam._match import match_particles
from tnapf_sim.slam.config import GmappingConfig
from tnapf_sim.slam.tiles import TilePool
from tnapf_sim.types import Pose2D, Scan

#: The earliest an update comes however few beams return (see GmappingConfig.full_scan_returns):
#: a tenth of linearUpdate / angularUpdate, so a scan of one return is not matched every 1.5 mm.
_MIN_DUE = 0.1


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
        self.height, self.width = height, width
        tiles = (-(-height // K.TILE), -(-width // K.TILE))
        # each particle's map: a table of tile indices into pools every particle shares
        self._tables = np.full((n, *tiles), -1, dtype=np.int32)
        self._htables = np.full((n, *tiles), -1, dtype=np.int32)
        self._pool = TilePool(K.TILE * K.TILE)
        self._hpool = TilePool(K.TILE * K.TILE * 3)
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
        return self.height, self.width

    @staticmethod
    def fixed_bytes(config: GmappingConfig, extent: MapExtent) -> int:
        """Memory the filter takes for a map of ``extent`` whatever is explored: the tile tables
        of every particle, and the dense maps :meth:`publish` builds at its peak: the uint8
        grid, the three float32 hit sums and the two float32 surface offsets made from them,
        and for the hit-ratio map float32 visits and ratios, for the log-odds map float32
        log-odds and float64 probabilities. Explored tiles come on top: 4 KiB each per particle
        holding its own copy, 12 KiB more where beams end."""
        res = config.delta
        w = math.ceil((extent.xmax - math.floor(extent.xmin / res) * res) / res - 1e-9)
        h = math.ceil((extent.ymax - math.floor(extent.ymin / res) * res) / res - 1e-9)
        tiles = -(-h // K.TILE) * -(-w // K.TILE)
        per_cell = 1 + 12 + 8 + (4 + 4 if config.published_map == "hit_ratio" else 4 + 8)
        return config.particles * tiles * (4 + 4) + h * w * per_cell

    def tile_bytes(self) -> int:
        """Bytes of the tile pools (every slot, in use or free)."""
        return self._pool.data.nbytes + self._hpool.data.nbytes

    def tiles_in_use(self) -> tuple[int, int]:
        """(log-odds tiles, hit tiles) some particle holds."""
        return self._pool.in_use(), self._hpool.in_use()

    def particle_map(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """Particle ``index``'s map as dense arrays: log-odds ``(h, w)`` (with ``particle_map``
        "hits", written only where beams ended) and hit sums ``(h, w, 3)``."""
        return (
            self._pool.dense(self._tables[index], self.shape),
            self._hpool.dense(self._htables[index], self.shape),
        )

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
        """Integrate a scan into every particle's map, in parallel. Each particle is granted free
        pool slots for the tiles it shares and must copy; one that runs short stops before a beam
        and resumes, with more, in the next round (bounded: a round grants every beam's worst case)."""
        cfg = self.config
        ranges, angles, _, kinds = beams
        if cfg.particle_map == "hits":
            kinds = np.where(kinds == 1, K.HIT_ONLY, 0)
        model = (np.float32(cfg.l_occ), np.float32(cfg.l_free), np.float32(cfg.clamp_min),
                 np.float32(cfg.clamp_max))  # fmt: skip
        n = len(self.poses)
        longest = float(ranges.max()) / cfg.delta if len(ranges) else 0.0
        chunk = max(64, 2 * (int(longest) >> K.TILE_SHIFT) + 8)
        active = np.arange(n, dtype=np.int64)
        first = np.zeros(n, dtype=np.int64)
        for _ in range(len(ranges) + 1):  # each round takes every unfinished particle past a beam
            m = len(active)
            granted = self._pool.take(m * chunk).reshape(m, chunk)
            hgranted = self._hpool.take(m * 8).reshape(m, 8)
            olds = np.full((m, chunk), -1, dtype=np.int32)
            holds = np.full((m, 8), -1, dtype=np.int32)
            used = np.zeros(m, dtype=np.int64)
            hused = np.zeros(m, dtype=np.int64)
            K.integrate_particles_tiled(
                active, self._tables, self._pool.data, self._pool.refs, granted, olds, used, self._htables,
                self._hpool.data, self._hpool.refs, hgranted, holds, hused, first, self.height, self.width,
                self.x0, self.y0, cfg.delta, self.poses, ranges, angles, kinds, *model,
            )  # fmt: skip
            self._pool.settle(granted, olds, used)
            self._hpool.settle(hgranted, holds, hused)
            going = first >= 0
            if not going.any():
                return
            active, first = active[going], first[going]
        raise AssertionError("tile integration made no progress")  # unreachable: a round grants enough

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
        due = 1.0
        if cfg.full_scan_returns > 0.0 and len(scan):
            # fewer returns, sooner updates: gmapping's thresholds assume whole scans (see the
            # config). Counted on the scan as the lidar gave it, before the speckle filter, and
            # never more often than a tenth of the thresholds.
            returned = 1.0 - np.count_nonzero(np.isnan(scan.ranges)) / len(scan)
            due = max(_MIN_DUE, min(1.0, returned / cfg.full_scan_returns))
        if cfg.speckle_filter_distance > 0:
            scan = speckle_filter(scan, cfg.speckle_filter_distance)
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
        if self._travel < cfg.linearUpdate * due and self._turn < cfg.angularUpdate * due:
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
            # the shared climb counts step sizes; gmapping's iterations count the halvings after
            # the first round, one fewer
            poses, loglik, matched = match_particles(
                self._tables, self._pool.data, self._htables, self._hpool.data, self.height, self.width,
                self.x0, self.y0, cfg.delta, self.poses, ranges, angles, use,
                cfg.kernelSize, cfg.sigma, cfg.lsigma, np.float32(0.0), cfg.lstep, cfg.astep,
                cfg.iterations + 1, cfg.minimumScore,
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
        """Low-variance (systematic) resampling; the chosen particles' maps are shared, not copied
        (a tile is copied when a particle first writes it)."""
        n = len(weights)
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.searchsorted(np.cumsum(weights), positions)
        idx = np.minimum(idx, n - 1)
        self._tables = self._tables[idx]
        self._htables = self._htables[idx]
        self._pool.recount(self._tables)
        self._hpool.recount(self._htables)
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

    def logodds_map(self, sums: np.ndarray | None = None) -> np.ndarray:
        """The map rebuilt from the best particle's trajectory and every scan used (and into
        ``sums``, ``(h, w, 3)``, the beam ends' offset sums and counts per cell, if given)."""
        logodds = np.zeros(self.shape, dtype=np.float32)
        for pose, scan in zip(self.trajectory(), self.scans, strict=True):
            self._integrate(logodds, self._no_hits if sums is None else sums, pose, self._beams(scan))
        return logodds

    def hit_counts(self) -> tuple[np.ndarray, np.ndarray]:
        """(hits, visits) per cell along the best particle's trajectory and every scan used: the
        beams that ended in a cell, and those that ended in it or passed through it."""
        sums, visits = self._hit_sums()
        return sums[..., 2].copy(), visits

    def _hit_sums(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`hit_counts` with the beam ends' offset sums: ``(h, w, 3)`` sums (x offset,
        y offset, count) and the visits."""
        cfg = self.config
        # one pass of the mapping kernel with unit steps and no clamp counts the visits, and its
        # hit accumulator's third channel counts the hits
        visits = np.zeros(self.shape, dtype=np.float32)
        sums = np.zeros((*self.shape, 3), dtype=np.float32)
        one, big = np.float32(1.0), np.float32(np.finfo(np.float32).max)
        for pose, scan in zip(self.trajectory(), self.scans, strict=True):
            ranges, angles, _, kinds = self._beams(scan)
            K.integrate_scan(
                visits, sums, self.x0, self.y0, cfg.delta, pose[0], pose[1], pose[2], ranges, angles,
                kinds, one, one, np.float32(-1.0), big,
            )  # fmt: skip
        return sums, visits

    def publish(self) -> OccupancyGrid:
        """The trinary map (``published_map``): by default gmapping's hit ratio against
        occ_thresh (unknown where no beam reached); or the log-odds occupied above
        occupied_thresh, free below free_thresh, else unknown. Either carries the mean beam end
        of every cell a beam ended in (``OccupancyGrid.surface``)."""
        cfg = self.config
        cells = np.full(self.shape, UNKNOWN, dtype=np.uint8)
        if cfg.published_map == "hit_ratio":
            sums, visits = self._hit_sums()
            hits = sums[..., 2]
            seen = visits > 0
            ratio = np.divide(hits, visits, out=np.zeros_like(hits), where=seen)
            cells[seen] = FREE
            cells[seen & (ratio > cfg.occ_thresh)] = OCCUPIED
        else:
            sums = np.zeros((*self.shape, 3), dtype=np.float32)
            logodds = self.logodds_map(sums)
            prob = 1.0 / (1.0 + np.exp(-logodds.astype(np.float64)))
            cells[prob > cfg.occupied_thresh] = OCCUPIED
            cells[prob < cfg.free_thresh] = FREE
        count = sums[..., 2:3]
        surface = np.full((*self.shape, 2), np.nan, dtype=np.float32)
        np.divide(sums[..., :2], count, out=surface, where=count > 0)
        # a mean of float32 sums can drift past the cell's border (thousands of ends on it)
        np.clip(surface, -0.5 * cfg.delta, 0.5 * cfg.delta, out=surface)
        surface.setflags(write=False)  # handed over, not copied
        return OccupancyGrid(cells, cfg.delta, (self.x0, self.y0, 0.0), surface=surface)

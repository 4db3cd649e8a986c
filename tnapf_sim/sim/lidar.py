"""A 360-degree ray-cast range finder with the RPLidar A1's range window and noise model."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from tnapf_sim.sim.config import LidarConfig
from tnapf_sim.sim.faults import LidarFaults
from tnapf_sim.types import Scan

#: The ray-cast threads that ``threads: 0`` ("every core") stands for in this process: 0 (every
#: core) unless :func:`share_the_cores` said the process is one of several sharing them.
_EVERY_CORE = 0


def share_the_cores(threads: int = 1) -> None:
    """Make "every core" mean ``threads`` ray-cast threads in this process, for a process that is
    one of several workers on the same cores (a sweep's Dask worker, a test process): the ray
    threads of sibling processes fighting over the cores cost more processor time than they save.
    A lidar configured with a thread count of its own keeps it. The rays are the same either way."""
    global _EVERY_CORE
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ValueError(f"ray-cast threads must be a whole number >= 0 (0: every core), got {threads!r}")
    _EVERY_CORE = threads


def every_core_threads() -> int:
    """What ``threads: 0`` casts on in this process: 0 (every core) or what :func:`share_the_cores` set."""
    return _EVERY_CORE


def beam_angles(beams: int) -> np.ndarray:
    """Beam angles in the sensor frame: ``beams`` evenly spaced from -pi, counter-clockwise."""
    return -math.pi + 2.0 * math.pi * np.arange(beams) / beams


def apply_range_model(
    true_ranges: np.ndarray,
    config: LidarConfig,
    rng: np.random.Generator,
    faults: LidarFaults | None = None,
    fault_rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Turn exact distances (``inf`` for no hit) into reported ranges following REP-117.

    Gaussian error with standard deviation ``max(noise_min, noise_fraction * range)``, then beams
    dropped with probability ``dropout`` become NaN, readings past range_max become +inf and
    readings closer than range_min become -inf. Draws are made for every beam whether or not it
    hit, so one seed gives the same noise sequence whatever the scene.

    ``faults`` (drawn from ``fault_rng``, so that the sensor's own draws stay the same with or
    without them) scale the noise, add a bias, false returns short of the true range and more
    dropped beams.
    """
    n = true_ranges.shape[0]
    noise = rng.standard_normal(n)
    dropped = rng.random(n) < config.dropout
    hit = np.isfinite(true_ranges)
    sigma = np.maximum(config.noise_min, config.noise_fraction * np.where(hit, true_ranges, 0.0))
    if faults is not None and faults.active:
        sigma = sigma * faults.noise_scale
        u_drop, u_spur, u_where = fault_rng.random((3, n))
        dropped |= u_drop < faults.dropout
        reach = np.minimum(np.where(hit, true_ranges, config.range_max), config.range_max)
        spurious = u_spur < faults.spurious_rate
        true_ranges = np.where(spurious, config.range_min + u_where * (reach - config.range_min), true_ranges)
        hit = hit | spurious
        true_ranges = np.where(hit, true_ranges + faults.bias_m, true_ranges)
    ranges = np.where(hit, true_ranges + sigma * noise, np.inf)
    ranges = np.where(ranges > config.range_max, np.inf, ranges)
    ranges = np.where(ranges < config.range_min, -np.inf, ranges)
    ranges[dropped] = np.nan
    return ranges


#: Beams leave the optical centre but are cast from this far out (m). Bullet reports a hit at
#: distance zero for about half of the rays that start inside the sensor's own housing (measured
#: on the Kobuki URDF), so rays start just outside it; the offset is well inside range_min.
RAY_START = 0.05


class Lidar:
    """Casts one batch of rays per scan from the lidar link of a robot body.

    The rays are given once, in the link's frame; PyBullet moves them with the link, so a scan
    costs one call and no per-scan transform in Python (and a tilting base tilts the beams).
    """

    def __init__(
        self,
        cid: int,
        body: int,
        link: int,
        config: LidarConfig,
        rng: np.random.Generator,
        faults: LidarFaults | None = None,
        fault_rng: np.random.Generator | None = None,
    ) -> None:
        if config.range_min < RAY_START:
            raise ValueError(
                f"lidar.range_min must be at least {RAY_START} m (rays start outside the housing)"
            )
        self.cid = cid
        self.body = body
        self.link = link
        self.config = config
        self.angles = beam_angles(config.beams)
        self.faults = faults
        self._fault_rng = fault_rng
        # a sensor mounted turned casts its beams turned but reports them at the nominal angles
        cast = self.angles + (math.radians(faults.yaw_offset_deg) if faults is not None else 0.0)
        dirs = np.column_stack((np.cos(cast), np.sin(cast), np.zeros(config.beams)))
        self._ray_from = (RAY_START * dirs).tolist()
        self._ray_to = (config.range_max * dirs).tolist()
        self._rng = rng

    def true_ranges(self) -> np.ndarray:
        """Exact distance along each beam to the first surface within range_max (inf if none)."""
        results = p.rayTestBatch(
            self._ray_from,
            self._ray_to,
            parentObjectUniqueId=self.body,
            parentLinkIndex=self.link,
            numThreads=self.config.threads or _EVERY_CORE,
            physicsClientId=self.cid,
        )
        frac = np.fromiter((r[2] if r[0] >= 0 else np.inf for r in results), dtype=float, count=len(results))
        return RAY_START + frac * (self.config.range_max - RAY_START)

    def scan(self, time: float) -> Scan:
        cfg = self.config
        ranges = apply_range_model(self.true_ranges(), cfg, self._rng, self.faults, self._fault_rng)
        return Scan(time, self.angles, ranges, np.isfinite(ranges), cfg.range_min, cfg.range_max)

"""gmapping-lite settings, under gmapping's own parameter names."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from tnapf_sim.config_tree import require_choice, require_count, require_non_negative, require_positive
from tnapf_sim.errors import suggest

#: The published map's models (``GmappingConfig.published_map``).
PUBLISHED_MAPS = ("logodds", "hit_ratio")

#: What each particle's own map records (``GmappingConfig.particle_map``).
PARTICLE_MAPS = ("logodds", "hits")


@dataclass(frozen=True)
class GmappingConfig:
    """Parameters of the filter, named as slam_gmapping names them (so the camelCase is on purpose).

    Defaults are the ROS slam_gmapping defaults, except where the TurtleBot's gmapping launch file
    (the paper's robot) sets its own: linearUpdate 0.5 m, angularUpdate 0.436 rad and the odometry
    noise srr/srt/str/stt 0.01/0.02/0.01/0.02, which match the simulated Kobuki's wheel odometry.
    Two matcher settings differ from gmapping's, on measurement (docs/mapping.md): sigma 0.01
    instead of 0.05 and kernelSize 2 instead of 1. With the climb's sixth step size (iterations
    below) they took the corridor's trajectory error from 3.8 cm to about 2 cm (mean of five
    seeds) and its worst seeds from 6 cm to under 3 cm; a map a few centimetres off is a goal
    missed by as much.

    Attributes:
        particles: number of particles.
        linearUpdate / angularUpdate: travel (m) / turn (rad) since the last update that triggers
            the next one.
        resampleThreshold: resample when Neff falls below this fraction of ``particles``.
        srr, srt, str, stt: odometry noise: translation from translation, translation from
            rotation... as gmapping's motion model uses them (standard deviations per unit).
        sigma: width of the match score kernel exp(-d^2 / sigma) (m^2, as gmapping).
        kernelSize: half-width (cells) of the window searched for a matching occupied cell.
        lstep / astep: initial hill-climb steps (m / rad).
        iterations: gmapping's optRecursiveIterations: how often the climb halves its steps
            after the first round. Its loop tries one more step size than it halves, so 5 tries
            six (lstep to lstep / 32), as here. Before December 2026 this setting counted the
            step sizes and its default was 6; a configuration that sets 6 now tries seven.
        lsigma: log-likelihood width: each beam contributes -d^2 / lsigma.
        ogain: weight tempering: w ~ exp((l - l_max) / (ogain * particles)).
        lskip: use every (lskip + 1)-th beam for matching.
        minimumScore: a match scoring below this is rejected and odometry kept.
        maxUrange: beams longer than this (m) only clear free space up to it; 0 = the sensor's range_max.
        delta: map resolution (m).
        occupied_thresh / free_thresh: a cell of the published log-odds map is occupied above,
            free below these occupancy probabilities, unknown between (map_saver's 0.65 / 0.196).
            gmapping's own occ_thresh applies to its hit-ratio map (``published_map``).
        p_occ / p_free: inverse sensor model (hit / pass-through probability, as log-odds steps).
        clamp_min / clamp_max: log-odds clamping (OctoMap's -2 / 3.5), so cells stay changeable.
        speckle_filter_distance: run laser_filters' ScanSpeckleFilter (distance mode, one beam
            each side) on every scan before the filter sees it: a return stays only if a
            neighbouring beam's return is within this (m). 0 (the default) passes scans as they
            come. A false echo is seen by one beam, a solid by several (docs/mapping.md).
        published_map: how the published map is made from the best particle's trajectory:
            "hit_ratio" (the default) is gmapping's own map: each cell's hits over the beams
            that reached it (passed through or ended in it), occupied above occ_thresh, free at
            or below it, unknown where no beam reached. "logodds" thresholds the clamped
            log-odds by occupied_thresh and free_thresh. One stray return in a cell crossed by
            many beams leaves it free in the hit-ratio map, where one hit after the clamp's
            floor leaves the log-odds cell unknown, and unknown is lethal to the planner.
        occ_thresh: gmapping's occupancy threshold of the hit-ratio map (its 0.25).
        particle_map: what each particle's own map, the one its scans are matched to, records.
            "logodds": every beam, as the published log-odds map (cells it passes through
            freed, its end occupied, clamped), so a wall crossed by enough later beams is
            erased. "hits": the beams' end cells alone, as slam_gmapping keeps them (it turns
            the particles' map generation off and traces the free cells only for the published
            map); a cell once hit stays a wall the matcher can use, and an update writes one
            cell a beam instead of a ray.
        full_scan_returns: an extension of gmapping's update rule for sensors that drop beams. A
            scan whose beams return (anything but a dropped beam, NaN) at least this fraction
            of the time makes an update due after linearUpdate / angularUpdate, as in gmapping;
            one with a fraction f below it makes it due after f / full_scan_returns of them
            (never less than a tenth), so the filter gets about as many returns per metre as
            from whole scans. Counted before the speckle filter. 0 keeps gmapping's rule. The
            Kobuki's lidar drops 1 % of its beams, so the default (0.9) changes nothing on its
            scans; at 80 % dropout an update comes every 0.11 m instead of 0.5 m
            (docs/mapping.md, "Under bad sensors"). A recording whose driver reports a missing
            return as NaN, not +inf, is mapped on this rule too.
    """

    particles: int = 30
    linearUpdate: float = 0.5
    angularUpdate: float = 0.436
    resampleThreshold: float = 0.5
    srr: float = 0.01
    srt: float = 0.02
    str: float = 0.01
    stt: float = 0.02
    sigma: float = 0.01
    kernelSize: int = 2
    lstep: float = 0.05
    astep: float = 0.05
    iterations: int = 5
    lsigma: float = 0.075
    ogain: float = 3.0
    lskip: int = 0
    minimumScore: float = 0.0
    maxUrange: float = 0.0
    delta: float = 0.05
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    p_occ: float = 0.7
    p_free: float = 0.4
    clamp_min: float = -2.0
    clamp_max: float = 3.5
    speckle_filter_distance: float = 0.0
    published_map: str = "hit_ratio"
    particle_map: str = "logodds"
    occ_thresh: float = 0.25
    full_scan_returns: float = 0.9

    def __post_init__(self) -> None:
        require_count("gmapping", self, "particles")
        require_count("gmapping", self, "kernelSize", "lskip", "iterations", minimum=0)
        require_non_negative(
            "gmapping",
            self,
            "linearUpdate",
            "angularUpdate",
            "srr",
            "srt",
            "str",
            "stt",
            "minimumScore",
            "maxUrange",
            "speckle_filter_distance",
        )
        require_choice("gmapping", self, "published_map", PUBLISHED_MAPS)
        require_choice("gmapping", self, "particle_map", PARTICLE_MAPS)
        require_positive("gmapping", self, "sigma", "lstep", "astep", "lsigma", "ogain", "delta")
        for name in ("resampleThreshold", "occupied_thresh", "free_thresh", "p_occ", "p_free", "occ_thresh"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 < v < 1.0:
                raise ValueError(f"gmapping.{name} must be a number strictly between 0 and 1, got {v!r}")
        v = self.full_scan_returns
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
            raise ValueError(f"gmapping.full_scan_returns must be a number from 0 to 1, got {v!r}")
        if self.p_occ <= 0.5 or self.p_free >= 0.5:
            raise ValueError(f"p_occ ({self.p_occ}) must exceed 0.5 and p_free ({self.p_free}) stay below it")
        if self.free_thresh >= self.occupied_thresh:
            raise ValueError(
                f"free_thresh ({self.free_thresh}) must be below occupied_thresh ({self.occupied_thresh})"
            )
        if not self.clamp_min < 0.0 < self.clamp_max:
            raise ValueError(
                "log-odds clamp must satisfy clamp_min < 0 < clamp_max, "
                f"got {self.clamp_min}, {self.clamp_max}"
            )

    @property
    def l_occ(self) -> float:
        return math.log(self.p_occ / (1.0 - self.p_occ))

    @property
    def l_free(self) -> float:
        return math.log(self.p_free / (1.0 - self.p_free))

    def scaled_noise(self, factor: float) -> GmappingConfig:
        """The same filter with srr/srt/str/stt multiplied by ``factor``."""
        return replace(
            self, srr=self.srr * factor, srt=self.srt * factor, str=self.str * factor, stt=self.stt * factor
        )

    def with_overrides(self, overrides: dict[str, Any]) -> GmappingConfig:
        """A copy with some parameters changed; unknown names suggest the closest one."""
        names = [f.name for f in fields(self)]
        for key in overrides:
            if key not in names:
                raise ValueError(f"unknown gmapping parameter {key!r}{suggest(key, names)}")
        return replace(self, **overrides)

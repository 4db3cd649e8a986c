"""gmapping-lite on recorded data: scans with the odometry pose each was taken at, from any source
(a CARMEN log, a ROS 2 bag, a simulated run), in time order.

The map's extent is found from the data unless given: the odometry poses' bounding box grown by
the range the filter integrates (``maxUrange``, else each scan's ``range_max``, at most 30 m), so
every integrated cell is on the map. The particles share map tiles, so memory follows the area
explored; a map is refused when what it takes whatever is explored (the published map and every
particle's tile table, :meth:`GmappingLite.fixed_bytes`) exceeds :data:`MAX_FIXED_BYTES`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from tnapf_sim.errors import TnapfError
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.slam.config import GmappingConfig
from tnapf_sim.slam.quality import ate_aligned_rmse, ate_rmse, rpe
from tnapf_sim.slam.rbpf import GmappingLite, MapExtent
from tnapf_sim.types import Pose2D, Scan

#: The most memory (bytes) a map may take before anything is explored: 2 GiB, about a 430 m square at
#: 0.05 m with 30 particles and the hit-ratio map, 400 m with the log-odds one (explored tiles come on
#: top: 4 KiB per 1.6 m square per copy).
MAX_FIXED_BYTES = 2 * 1024**3
#: How far beyond the driven area the found extent reaches at most (m).
MAX_REACH_M = 30.0


@dataclass(frozen=True)
class Recording:
    """Scans in time order with the odometry pose of the sensor at each, and optionally a reference
    trajectory (``(n, 3)`` poses at ``reference_times``) to score the estimate against.

    ``skipped`` counts what a reader left out, by reason (shown to the user as a warning).
    """

    source: str
    scans: Sequence[Scan]
    odometry: Sequence[Pose2D]
    reference: np.ndarray | None = None
    reference_times: np.ndarray | None = None
    skipped: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.scans) != len(self.odometry):
            raise ValueError("a recording needs one odometry pose per scan")
        if not self.scans:
            # what the file held instead, the commonest first, so a log of another laser
            # message or a file of another kind says so
            held = sorted(self.skipped.items(), key=lambda kv: -kv[1])
            seen = ", ".join(f"{n} {what}" for what, n in held[:3]) + (", ..." if len(held) > 3 else "")
            raise TnapfError(
                f"{self.source}: no scans with odometry to map from" + (f" (it held {seen})" if seen else "")
            )


@dataclass(frozen=True)
class RecordedMapping:
    """What mapping a recording produced: the map, the best particle's trajectory and raw odometry
    at each update (and their times), and figures that need no ground truth (plus ATE when the
    recording has a reference)."""

    grid: OccupancyGrid
    estimate: np.ndarray
    odometry: np.ndarray
    times: np.ndarray
    report: dict


def found_extent(recording: Recording, config: GmappingConfig) -> MapExtent:
    """The odometry's bounding box grown by the integrated range (see the module docstring)."""
    xy = np.array([(p.x, p.y) for p in recording.odometry])
    reach = config.maxUrange if config.maxUrange > 0 else max(s.range_max for s in recording.scans)
    reach = min(reach, MAX_REACH_M)
    lo = xy.min(axis=0) - reach
    hi = xy.max(axis=0) + reach
    return MapExtent(float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def map_recording(
    recording: Recording,
    config: GmappingConfig | None = None,
    extent: MapExtent | None = None,
    seed: int | np.random.SeedSequence = 0,
) -> RecordedMapping:
    """Run gmapping-lite over a recording, scan by scan.

    Raises:
        TnapfError: the map would take more than :data:`MAX_FIXED_BYTES` before anything is explored.
    """
    config = config or GmappingConfig()
    extent = extent or found_extent(recording, config)
    need = GmappingLite.fixed_bytes(config, extent)
    if need > MAX_FIXED_BYTES:
        w, h = extent.xmax - extent.xmin, extent.ymax - extent.ymin
        raise TnapfError(
            f"{recording.source}: a {w:.0f} x {h:.0f} m map at {config.delta:g} m with {config.particles} "
            f"particles would take {need / 1024**3:.1f} GiB before anything is explored, more than "
            f"{MAX_FIXED_BYTES / 1024**3:.0f} GiB; give a smaller --extent, a shorter --max-range or a "
            "coarser --param delta"
        )
    slam = GmappingLite(config, extent, recording.odometry[0], seed=seed)
    odometry, times, update_ms, neffs, matched = [], [], [], [], []
    for scan, odom in zip(recording.scans, recording.odometry, strict=True):
        t0 = time.perf_counter()
        info = slam.process(scan, odom)
        if info.updated:
            if odometry:  # the first scan starts the map; it is not an update
                update_ms.append(1e3 * (time.perf_counter() - t0))
                neffs.append(info.neff)
                matched.append(info.matched_fraction)
            odometry.append(odom.as_array())
            times.append(scan.time)
    estimate = slam.trajectory()
    report = {
        "scans": len(recording.scans),
        "updates": slam.updates,
        "resamples": slam.resamples,
        "neff_mean": float(np.mean(neffs)) if neffs else math.nan,
        "neff_min": float(np.min(neffs)) if neffs else math.nan,
        "matched_fraction_mean": float(np.nanmean(matched)) if matched else math.nan,
        "update_ms_median": float(np.median(update_ms)) if update_ms else math.nan,
        "update_ms_p90": float(np.percentile(update_ms, 90)) if update_ms else math.nan,
        "extent": [extent.xmin, extent.ymin, extent.xmax, extent.ymax],
        "skipped": dict(recording.skipped),
    }
    times_arr = np.array(times)
    if recording.reference is not None and len(recording.reference):
        ref = _reference_at(recording, times_arr)
        report["ate_m"] = ate_rmse(estimate, ref)
        report["ate_aligned_m"] = ate_aligned_rmse(estimate, ref)
        report["odometry_ate_m"] = ate_rmse(np.array(odometry), ref)
        report["odometry_ate_aligned_m"] = ate_aligned_rmse(np.array(odometry), ref)
        report.update(rpe(estimate, ref))
        report.update(
            {f"odometry_{k}": v for k, v in rpe(np.array(odometry), ref).items() if k != "rpe_delta_m"}
        )
    return RecordedMapping(slam.publish(), estimate, np.array(odometry), times_arr, report)


def _reference_at(recording: Recording, times: np.ndarray) -> np.ndarray:
    """The reference poses at ``times``, linearly interpolated (yaw through its unwrapped angle)."""
    t = np.asarray(recording.reference_times, dtype=float)
    ref = np.asarray(recording.reference, dtype=float)
    yaw = np.unwrap(ref[:, 2])
    out = np.column_stack(
        [np.interp(times, t, ref[:, 0]), np.interp(times, t, ref[:, 1]), np.interp(times, t, yaw)]
    )
    return out


@dataclass(frozen=True)
class OdometryNoise:
    """How :func:`perturb_odometry` makes odometry from a corrected (reference) trajectory.

    Each motion increment between consecutive scans, (dx, dy, dyaw) in the frame of the earlier
    pose with d = hypot(dx, dy), becomes

        dx' = dx (1 + translation n1),  dy' = dy (1 + translation n1),
        dyaw' = dyaw (1 + rotation n2) + radians(drift_deg_per_m) d,

    with n1, n2 independent standard normal draws per increment; the increments are composed from
    the first reference pose. ``translation`` and ``rotation`` are relative standard deviations
    (0.05: 5 %); the drift is a steady turn per metre travelled (a wheel radius mismatch), the
    error scan matching has to take out.
    """

    translation: float = 0.05
    rotation: float = 0.05
    drift_deg_per_m: float = 2.0

    def __post_init__(self) -> None:
        for name in ("translation", "rotation"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"odometry noise {name} must be a non-negative number, got {v!r}")
        if not math.isfinite(self.drift_deg_per_m):
            raise ValueError(
                f"odometry drift must be a finite number of degrees per metre, got {self.drift_deg_per_m!r}"
            )


def perturb_odometry(
    recording: Recording, noise: OdometryNoise, seed: int | np.random.SeedSequence = 0
) -> Recording:
    """The recording with its poses as the reference (at the scan times) and odometry made from
    them with ``noise`` (see :class:`OdometryNoise`), seeded: the benchmark form of a corrected
    log, whose poses were already optimised. A reference the recording had is replaced."""
    rng = np.random.default_rng(seed)
    poses = recording.odometry
    z = rng.standard_normal((len(poses), 2))
    drift = math.radians(noise.drift_deg_per_m)
    out = [poses[0]]
    for k in range(1, len(poses)):
        d = poses[k].relative_to(poses[k - 1])
        travel = math.hypot(d.x, d.y)
        scale = 1.0 + noise.translation * z[k, 0]
        yaw = d.yaw * (1.0 + noise.rotation * z[k, 1]) + drift * travel
        out.append(out[-1].compose(Pose2D(d.x * scale, d.y * scale, yaw)))
    return Recording(
        recording.source,
        recording.scans,
        out,
        reference=np.array([p.as_array() for p in poses]),
        reference_times=np.array([scan.time for scan in recording.scans]),
        skipped=dict(recording.skipped),
    )


def as_recording(source: str, records: Iterable[tuple[Scan, Pose2D]], **extra) -> Recording:
    scans, odometry = [], []
    for scan, odom in records:
        scans.append(scan)
        odometry.append(odom)
    return Recording(source, scans, odometry, **extra)

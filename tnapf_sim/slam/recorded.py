"""gmapping-lite on recorded data: scans with the odometry pose each was taken at, from any source
(a CARMEN log, a ROS 2 bag, a simulated run), in time order.

The map's extent is found from the data unless given: the odometry poses' bounding box grown by
the range the filter integrates (``maxUrange``, else each scan's ``range_max``, at most 30 m), so
every integrated cell is on the map. Maps are limited to 100 x 100 m.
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
from tnapf_sim.slam.quality import ate_rmse
from tnapf_sim.slam.rbpf import GmappingLite, MapExtent
from tnapf_sim.types import Pose2D, Scan

#: The largest map side (m) built from recorded data.
MAX_SIDE_M = 100.0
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
            raise TnapfError(f"{self.source}: no scans with odometry to map from")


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
        TnapfError: the map would be larger than :data:`MAX_SIDE_M` a side.
    """
    config = config or GmappingConfig()
    extent = extent or found_extent(recording, config)
    side = max(extent.xmax - extent.xmin, extent.ymax - extent.ymin)
    if side > MAX_SIDE_M:
        raise TnapfError(
            f"{recording.source}: the map would be {side:.0f} m a side, more than {MAX_SIDE_M:.0f} m; "
            "give a smaller --extent or a shorter --max-range"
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
        report["odometry_ate_m"] = ate_rmse(np.array(odometry), ref)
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


def as_recording(source: str, records: Iterable[tuple[Scan, Pose2D]], **extra) -> Recording:
    scans, odometry = [], []
    for scan, odom in records:
        scans.append(scan)
        odometry.append(odom)
    return Recording(source, scans, odometry, **extra)

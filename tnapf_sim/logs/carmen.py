"""CARMEN logs (plain or gzipped), the format of the Radish / Freiburg laser datasets: read into a
:class:`~tnapf_sim.slam.recorded.Recording`, and written from a simulated run.

Messages read (one per line, fields separated by spaces, ``#`` comments):

- ``FLASER n r1 .. rn x y theta odom_x odom_y odom_theta ts host logger_ts`` (``RLASER`` likewise):
  ``x y theta`` is the laser's pose in the odometry frame, which is what the filter is given. The
  message has no geometry: its ``n`` readings span 180 degrees from -90, ``pi / (n - 1)`` apart
  for odd ``n`` (181, 361) and ``pi / n`` for even ``n`` (the classic 180 at one degree).
- ``ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r1 .. rn
  n_remissions [..] laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fsd ssd
  turn_axis ts host logger_ts``: the geometry is the message's own.
- ``TRUEPOS true_x true_y true_theta odom_x odom_y odom_theta ts host logger_ts``: ground truth
  (simulated logs), used as the reference trajectory.
- One laser is mapped: a log with a front and a rear laser gives the front one, and one with
  the front laser in both formats gives ROBOTLASER1; the others are counted as skipped.
- ``ODOM`` and ``PARAM`` lines are read past: the laser messages carry their own poses (CARMEN
  applies the laser offset from PARAM when it writes them).

Timestamps: the laser messages' ``ts`` field. Some logs have none worth the name (all 0, or one
constant value written with too few digits, as in Radish's CSAIL log): when the laser stamps do
not strictly increase, every laser message is given a time from its order instead, at
:data:`NOMINAL_HZ`, and each ``TRUEPOS`` the time of the laser message before it (several between
two laser messages are spread evenly between them; one before the first is skipped and counted),
so the trajectories written from the log have increasing stamps that a tool like evo can pair.

A reading at or beyond the maximum range (``--max-range``, default 80 m for FLASER, the message's
own for ROBOTLASER1) is "no return" (REP-117 ``+inf``), not a wall. Other message types are
counted and skipped; a malformed laser line is an error naming the file and line.
"""

from __future__ import annotations

import gzip
import math
import zlib
from dataclasses import replace
from pathlib import Path

import numpy as np

from tnapf_sim.errors import InputFileError, plural
from tnapf_sim.slam.recorded import Recording
from tnapf_sim.types import Pose2D, Scan

#: FLASER's maximum range when none is given (m): the SICK LMS of the classic datasets.
FLASER_MAX_RANGE = 80.0
#: A range shorter than this is not a return (m).
MIN_RANGE = 0.01
#: The rate (Hz) laser messages are timed at when the log's own stamps do not increase.
NOMINAL_HZ = 10.0
_SKIP = {"ODOM", "PARAM", "SYNC", "NMEAGGA", "NMEARMC", "SONAR", "BUMPER", "SCANMARK", "POSITIONLASER"}


def _open(path: Path):
    try:
        raw = path.open("rb")
        magic = raw.read(2)
        raw.close()
        if magic == b"\x1f\x8b":
            return gzip.open(path, "rt", encoding="utf-8", errors="replace")
        return path.open("r", encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise InputFileError(f"{path}: file not found") from None
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read: {exc.strerror or exc}") from None


def _lines(path: Path, fh):
    """(line number, line) of an open log; a gzip stream that is damaged or cut short is an
    :class:`InputFileError` naming the file, not the decompressor's own exception."""
    try:
        yield from enumerate(fh, 1)
    except (EOFError, zlib.error, gzip.BadGzipFile) as exc:
        raise InputFileError(f"{path}: the gzip stream is damaged or cut short ({exc})") from None


def flaser_angles(n: int) -> np.ndarray:
    """The beam angles of an ``n``-reading FLASER (see the module docstring)."""
    step = math.pi / (n - 1) if n % 2 else math.pi / n
    return -math.pi / 2 + step * np.arange(n)


def _scan(t: float, angles: np.ndarray, raw: np.ndarray, max_range: float) -> Scan:
    ranges = np.where(raw >= max_range, np.inf, raw)
    ranges = np.where(raw < MIN_RANGE, -np.inf, ranges)
    return Scan(t, angles, ranges, np.isfinite(ranges), MIN_RANGE, max_range)


def read_carmen(path: str | Path, max_range: float | None = None) -> Recording:
    """A CARMEN log as a recording (see the module docstring).

    Raises:
        InputFileError: the file cannot be read, or a laser line is malformed (file and line named).
    """
    return carmen_recording(path, max_range)[0]


def carmen_recording(path: str | Path, max_range: float | None = None) -> tuple[Recording, str | None]:
    """A CARMEN log as a recording, and why its messages were timed by their order (None when
    its own stamps were used); see the module docstring.

    Raises:
        InputFileError: as :func:`read_carmen`.
    """
    path = Path(path)
    scans, odometry, kinds, truth = [], [], [], []
    skipped: dict[str, int] = {}
    with _open(path) as fh:
        for number, line in _lines(path, fh):
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            kind = fields[0]
            try:
                if kind in ("FLASER", "RLASER", "ROBOTLASER1"):
                    scan, pose = _laser(kind, fields, max_range)
                    scans.append(scan)
                    odometry.append(pose)
                    kinds.append(kind)
                elif kind == "TRUEPOS":
                    tx, ty, tth = (float(v) for v in fields[1:4])
                    truth.append((len(scans), float(fields[7]), (tx, ty, tth)))
                else:
                    key = kind if kind in _SKIP else f"unknown {kind}"
                    skipped[key] = skipped.get(key, 0) + 1
            except (ValueError, IndexError) as exc:
                raise InputFileError(f"{path}: line {number}: malformed {kind} message ({exc})") from None
    scans, odometry, truth = _one_laser(scans, odometry, kinds, truth, skipped)
    stamps = np.array([scan.time for scan in scans])
    retimed = None
    if len(stamps) > 1 and not (np.diff(stamps) > 0).all():
        retimed = _stamp_faults(stamps)
        scans = [replace(scan, time=k / NOMINAL_HZ) for k, scan in enumerate(scans)]
        truth = _timed_by_order(truth, skipped, np.arange(len(scans)) / NOMINAL_HZ)
    elif truth:
        truth = _checked_truth(truth, stamps, skipped)
    return (
        Recording(
            str(path),
            scans,
            odometry,
            reference=np.array([p for _, _, p in truth]) if truth else None,
            reference_times=np.array([t for _, t, _ in truth]) if truth else None,
            skipped=skipped,
        ),
        retimed,
    )


def _one_laser(scans: list, odometry: list, kinds: list, truth: list, skipped: dict[str, int]):
    """The messages of one laser: a log with a front and a rear laser (FLASER and RLASER) gives
    the filter the front one, and one that writes the front laser twice (FLASER and ROBOTLASER1)
    gives it ROBOTLASER1, which carries its geometry. The filter takes each message's laser
    pose as the robot's, so two lasers interleaved would have the pose jump by the lasers'
    offset, and turn half a circle, between neighbouring scans. TRUEPOS keep their place among
    the messages kept."""
    present = set(kinds)
    if len(present) < 2:
        return scans, odometry, truth
    chosen = next(k for k in ("ROBOTLASER1", "FLASER", "RLASER") if k in present)
    for kind in sorted(present - {chosen}):
        why = "the rear laser" if kind == "RLASER" else "the front laser again"
        skipped[f"{kind} messages ({why}; {chosen} is mapped)"] = kinds.count(kind)
    keep = np.array([k == chosen for k in kinds])
    # kept messages before each place: TRUEPOS's "lasers before it" counted among the kept
    before = np.concatenate(([0], np.cumsum(keep)))
    return (
        [scan for scan, k in zip(scans, keep, strict=True) if k],
        [pose for pose, k in zip(odometry, keep, strict=True) if k],
        [(int(before[after]), stamp, pose) for after, stamp, pose in truth],
    )


def _laser(kind: str, fields: list[str], max_range: float | None) -> tuple[Scan, Pose2D]:
    """A FLASER, RLASER or ROBOTLASER1 line's scan and the laser's odometry pose."""
    if kind in ("FLASER", "RLASER"):
        n = int(fields[1])
        # n readings, two poses, and ts host logger_ts: a count one off would read a range as x
        if n < 2 or len(fields) != n + 11:
            raise ValueError(f"{len(fields)} fields where {n} readings make {n + 11}")
        values = [float(v) for v in fields[2 : 2 + n + 6]]
        x, y, th = values[n : n + 3]
        t = float(fields[2 + n + 6])
        return _scan(t, flaser_angles(n), np.array(values[:n]), max_range or FLASER_MAX_RANGE), Pose2D(
            x, y, th
        )
    start, fov, res, mr = (float(v) for v in fields[2:6])
    n = int(fields[8])
    raw = np.array([float(v) for v in fields[9 : 9 + n]])
    k = 9 + n
    n_rem = int(fields[k])
    k += 1 + n_rem
    x, y, th = (float(v) for v in fields[k : k + 3])
    t = float(fields[k + 11])
    # readings, remissions, two poses, five velocities and offsets, ts host logger_ts
    if n < 2 or len(raw) != n or len(fields) != k + 14:
        raise ValueError(f"{len(fields)} fields where {n} readings and {n_rem} remissions make {k + 14}")
    angles = start + res * np.arange(n)
    if not abs(res * (n - 1) - fov) <= abs(res) + 1e-6:
        raise ValueError(f"{n} readings {res:g} rad apart do not span the field of view {fov:g}")
    return _scan(t, angles, raw, max_range or mr), Pose2D(x, y, th)


def _stamp_faults(stamps: np.ndarray) -> str:
    """Why laser ``stamps`` that do not strictly increase were replaced, in words."""
    if not stamps.any():
        return "the laser timestamps are all 0"
    finite = np.isfinite(stamps)
    steps = np.diff(stamps[finite])
    back = steps[steps < 0]
    faults = [f"{plural(int((~finite).sum()), 'stamp')} not a finite number"] if not finite.all() else []
    faults += [plural(int((steps == 0).sum()), "repeat")] if (steps == 0).any() else []
    faults += [f"{plural(len(back), 'step')} back, by up to {-back.min():.2f} s"] if len(back) else []
    distinct = plural(len(np.unique(stamps[finite])), "distinct stamp")
    return f"the laser timestamps do not increase ({len(stamps)} messages, {distinct}: {', '.join(faults)})"


def _checked_truth(truth: list, stamps: np.ndarray, skipped: dict[str, int]) -> list:
    """TRUEPOS on their own stamps when those increase and span the laser messages' time, else
    timed by their place among the laser messages (on the lasers' own stamps), with the reason
    counted in ``skipped``: interpolated on a clock of their own they would score the map
    against the wrong poses, and without a warning."""
    t = np.array([stamp for _, stamp, _ in truth])
    why = None
    if not np.isfinite(t).all() or (len(t) > 1 and not (np.diff(t) > 0).all()):
        why = "do not increase"
    elif len(t) > 1:
        covered = float(np.mean((stamps >= t[0]) & (stamps <= t[-1])))
        if covered < 0.5:
            why = f"span {covered:.0%} of the laser messages' {stamps[0]:.6g}-{stamps[-1]:.6g} s"
    if why is None:
        return truth
    skipped[f"TRUEPOS stamps that {why} (each pose takes the time of the laser message before it)"] = len(t)
    return _timed_by_order(truth, skipped, stamps)


def _timed_by_order(truth: list, skipped: dict[str, int], times: np.ndarray) -> list:
    """TRUEPOS ``(lasers before it, stamp, pose)`` timed by their place among the laser messages,
    whose times are ``times``: several after one laser message are spread evenly up to the next."""
    groups: dict[int, list] = {}
    for after, _, pose in truth:
        groups.setdefault(after, []).append(pose)
    out = []
    for after, poses in groups.items():
        if after == 0:  # no laser message to take a time from
            skipped["TRUEPOS before the first laser message (no laser time to give it)"] = len(poses)
            continue
        t0 = times[after - 1]
        if after < len(times):
            step = times[after] - t0
        else:  # after the last laser message: one of their usual steps
            step = times[after - 1] - times[after - 2] if after > 1 else 1.0 / NOMINAL_HZ
        # the first after laser message k has exactly its time
        out += [(after, float(t0 + step * j / len(poses)), p) for j, p in enumerate(poses)]
    return out


def carmen_text(times, scans, odometry, truth=None) -> str:
    """A CARMEN log of scans (ROBOTLASER1, their own geometry) with the sensor's odometry pose at
    each, and TRUEPOS lines of ground truth if given. Numbers are written with ``repr`` precision,
    so reading the log back gives the same floats; REP-117 ranges are written as the maximum range
    (``+inf``), 0 (``-inf``) and ``nan`` (a dropped beam, which CARMEN has no word for)."""
    lines = ["# CARMEN log written by tnapf_sim: ROBOTLASER1 with the odometry pose, TRUEPOS ground truth"]
    for k, (t, scan, odom) in enumerate(zip(times, scans, odometry, strict=True)):
        n = len(scan.ranges)
        res = (scan.angles[-1] - scan.angles[0]) / (n - 1)
        fov = res * (n - 1)
        ranges = np.where(scan.ranges == np.inf, scan.range_max, scan.ranges)
        ranges = np.where(ranges == -np.inf, 0.0, ranges)
        text = " ".join(repr(float(r)) for r in ranges)
        pose = f"{odom.x!r} {odom.y!r} {odom.yaw!r}"
        geometry = f"{float(scan.angles[0])!r} {float(fov)!r} {float(res)!r} {float(scan.range_max)!r}"
        lines.append(
            f"ROBOTLASER1 0 {geometry} 0.01 0 {n} {text} 0 {pose} {pose} 0 0 0 0 0 "
            f"{float(t)!r} tnapf_sim {float(t)!r}"
        )
        if truth is not None:
            p = truth[k]
            lines.append(f"TRUEPOS {p.x!r} {p.y!r} {p.yaw!r} {pose} {float(t)!r} tnapf_sim {float(t)!r}")
    return "\n".join(lines) + "\n"

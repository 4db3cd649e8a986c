"""A recording cut where the robot restarts, so that no map is spliced across a teleport.

A ``tnapf-sim run --log`` file holds the mapping drive and then one drive per planner, each of
which puts the robot back at the start pose and restarts its odometry; a bag recorded across a
simulator restart, or two recordings played into one, is the same. gmapping sees each restart as
an impossible motion and tears the map, so a recording is split into stretches, each mapped on
its own. A stretch begins at the first message of the recording or where

- ``/rosout`` says a drive starts (the line ``tnapf_sim.logs.mcap_log`` writes for each drive);
- the odometry, or the ground truth, moves more than :data:`JUMP_M` faster than
  :data:`MAX_SPEED`, or turns more than :data:`JUMP_RAD` faster than :data:`MAX_TURN_RATE`,
  between two consecutive samples (no robot a 2-D laser maps with moves like that: it was
  moved, or its odometry was reset);
- the clock of the scans or of the odometry goes back by more than :data:`CLOCK_BACK_S` (it was
  restarted).

Cuts are placed in the order the messages were recorded, not by stamp, since a restarted clock
repeats earlier stamps; odometry is interpolated within a stretch only. A restart that puts the
robot within those bounds of where it was, with no ``/rosout`` line, is not seen.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass

from tnapf_sim.slam.recorded import Recording

#: Consecutive pose samples further apart than this (m) mark a restart.
JUMP_M = 0.5
#: ... if the move between them is faster than this (m/s).
MAX_SPEED = 2.0
#: Consecutive pose samples turned further apart than this (rad) mark a restart ...
JUMP_RAD = 1.0
#: ... if the turn is faster than this (rad/s).
MAX_TURN_RATE = 4.0
#: A clock going back by more than this (s) marks a restart; less is taken as jitter between
#: publishers.
CLOCK_BACK_S = 1.0


@dataclass(frozen=True)
class Stretch:
    """One continuous stretch of a recording.

    Attributes:
        recording: its scans with odometry and its part of the reference trajectory.
        begins: why it begins where it does (``"the recording starts"`` for the first).
        span: the stamps of its first and last scan (s).
    """

    recording: Recording
    begins: str
    span: tuple[float, float]


@dataclass(frozen=True)
class RecordedInput:
    """A recording file as read for mapping.

    Attributes:
        source: the file or folder.
        stretches: its continuous stretches in recorded order (at least one).
        retimed: why the reader gave the messages times from their order instead of their own
            stamps (None when it did not).
        nominal_hz: the rate those times were given at, when ``retimed``.
    """

    source: str
    stretches: Sequence[Stretch]
    retimed: str | None = None
    nominal_hz: float | None = None


def pose_restarts(
    samples: Sequence[tuple[int, float, tuple[float, float, float]]], what: str, clock: bool = True
) -> list[tuple[int, str]]:
    """Where a stream of poses restarts: ``(position in the recording, why)`` for each sample that
    jumps away from the one recorded before it (see the module docstring).

    Args:
        samples: ``(position in the recording, stamp, (x, y, yaw))`` in recorded order.
        what: the stream's name in the reasons, e.g. ``"odometry"``.
        clock: whether a clock going back counts as a restart.
    """
    cuts = []
    for (_, t0, (x0, y0, a0)), (seq, t1, (x1, y1, a1)) in zip(samples, samples[1:], strict=False):
        moved = math.hypot(x1 - x0, y1 - y0)
        turned = abs(math.atan2(math.sin(a1 - a0), math.cos(a1 - a0)))
        dt = max(t1 - t0, 0.0)
        if clock and t1 < t0 - CLOCK_BACK_S:
            continue  # said by clock_restarts
        if moved > JUMP_M and moved > MAX_SPEED * dt:
            cuts.append((seq, f"{what} jumps {moved:.2f} m in {dt:.2f} s at {t1:.2f} s"))
        elif turned > JUMP_RAD and turned > MAX_TURN_RATE * dt:
            cuts.append((seq, f"{what} turns {turned:.2f} rad in {dt:.2f} s at {t1:.2f} s"))
    return cuts + (clock_restarts([(seq, t) for seq, t, _ in samples], what) if clock else [])


def clock_restarts(stamps: Sequence[tuple[int, float]], what: str) -> list[tuple[int, str]]:
    """Where a stream's clock goes back by more than :data:`CLOCK_BACK_S`: ``(position in the
    recording, why)``, from ``(position, stamp)`` in recorded order."""
    return [
        (seq, f"the {what} clock goes back {t0 - t1:.2f} s at {t1:.2f} s")
        for (_, t0), (seq, t1) in zip(stamps, stamps[1:], strict=False)
        if t1 < t0 - CLOCK_BACK_S
    ]


def intervals(cuts: Sequence[tuple[int, str]], scan_seqs: Sequence[int]) -> list[tuple[int, int, str]]:
    """The recording's positions cut into ``(first, past_last, why)`` intervals.

    Each stream notices a restart at its own first sample after it (the ``/rosout`` line, then
    the scans, the odometry, the ground truth), so cuts with no scan between them are one restart,
    cut at the earliest of them, the others joining its reason; cuts before the first scan are the
    recording's start.
    """
    scans = sorted(scan_seqs)
    out: list[tuple[int, int, str]] = []
    start, reasons = 0, ["the recording starts"]
    for seq, why in sorted(cuts):
        if _count_after(scans, start, seq) == 0:  # the same restart (or still the start)
            if start > 0 and why not in reasons:
                reasons.append(why)
            continue
        out.append((start, seq, "; ".join(reasons)))
        start, reasons = seq, [why]
    out.append((start, math.inf, "; ".join(reasons)))  # type: ignore[arg-type]
    return out


def _count_after(sorted_values: Sequence[int], lo: int, hi: int) -> int:
    """How many values lie in (lo, hi): a scan that opens a stretch is no scan between cuts."""
    return bisect.bisect_left(sorted_values, hi) - bisect.bisect_right(sorted_values, lo)

"""Path post-processing applied alike to every planner's output."""

from __future__ import annotations

import numpy as np

SMOOTHING = ("none", "shortcut")


def line_is_free(blocked: np.ndarray, a, b) -> bool:
    """Whether the straight segment between two points crosses only free cells.

    Points are ``(row, col)`` with cell centres at integers, so a cell path and a planner's
    continuous polyline (global_planner's) are checked alike. Every cell the segment passes
    through counts (a supercover walk), corners included, so a shortcut never slips between two
    diagonal obstacles.
    """
    (r0, c0), (r1, c1) = (float(v) for v in a), (float(v) for v in b)
    dr, dc = r1 - r0, c1 - c0
    # The segment changes cell where it crosses a cell edge (a half-integer on either axis).
    # Those points themselves (a point on an edge or a corner touches every cell round it) and
    # the midpoints between them visit every cell the segment passes through. Evenly spaced
    # samples missed the exact corner of a diagonal step and slipped between two obstacles.
    crossings = set()
    for lo, d in ((r0, dr), (c0, dc)):
        if d:
            first, last = sorted((lo, lo + d))
            for edge in np.arange(np.ceil(first - 0.5), np.floor(last - 0.5) + 1) + 0.5:
                t = (edge - lo) / d
                if 0.0 < t < 1.0:
                    crossings.add(float(t))
    ts = sorted({0.0, 1.0} | crossings)
    ts = ts + [(p + q) / 2 for p, q in zip(ts[:-1], ts[1:], strict=True)]
    rows, cols = blocked.shape
    for t in ts:
        r, c = r0 + t * dr, c0 + t * dc
        for rr in {int(np.floor(r + 0.5 - 1e-9)), int(np.floor(r + 0.5 + 1e-9))}:
            for cc in {int(np.floor(c + 0.5 - 1e-9)), int(np.floor(c + 0.5 + 1e-9))}:
                if not (0 <= rr < rows and 0 <= cc < cols) or blocked[rr, cc]:
                    return False
    return True


def shortcut(path: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight pruning: from each kept point, jump to the farthest later one in sight.

    ``path`` holds cells or continuous ``(row, col)`` points (a polyline); the kept points are
    returned as given, in the same dtype.
    """
    path = np.asarray(path)
    if len(path) <= 2:
        return path.copy()
    keep = [0]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not line_is_free(blocked, tuple(path[i]), tuple(path[j])):
            j -= 1
        keep.append(j)
        i = j
    return path[keep]


def smooth(path: np.ndarray, blocked: np.ndarray, method: str) -> np.ndarray:
    if method == "none":
        return np.asarray(path).copy()
    if method == "shortcut":
        return shortcut(path, blocked)
    raise ValueError(f"unknown smoothing {method!r}; expected one of {', '.join(SMOOTHING)}")

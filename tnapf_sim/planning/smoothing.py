"""Path post-processing applied alike to every planner's output."""

from __future__ import annotations

import numpy as np

SMOOTHING = ("none", "shortcut")


def line_is_free(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether the straight segment between two cell centres crosses only free cells.

    Every cell the segment passes through counts (a supercover walk), corners included, so a
    shortcut never slips between two diagonal obstacles.
    """
    (r0, c0), (r1, c1) = a, b
    dr, dc = r1 - r0, c1 - c0
    # The segment changes cell where it crosses a cell edge, at t = (k + 1/2) / |d| on each axis.
    # Those points themselves (a point on an edge or a corner touches every cell round it) and
    # the midpoints between them visit every cell the segment passes through. Evenly spaced
    # samples missed the exact corner of a diagonal step and slipped between two obstacles.
    crossings = {(k + 0.5) / abs(d) for d in (dr, dc) if d for k in range(abs(d))}
    ts = sorted({0.0, 1.0} | crossings)
    ts = ts + [(p + q) / 2 for p, q in zip(ts[:-1], ts[1:], strict=True)]
    for t in ts:
        r, c = r0 + t * dr, c0 + t * dc
        for rr in {int(np.floor(r + 0.5 - 1e-9)), int(np.floor(r + 0.5 + 1e-9))}:
            for cc in {int(np.floor(c + 0.5 - 1e-9)), int(np.floor(c + 0.5 + 1e-9))}:
                if blocked[rr, cc]:
                    return False
    return True


def shortcut(path: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Greedy line-of-sight pruning: from each kept cell, jump to the farthest later cell in sight."""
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

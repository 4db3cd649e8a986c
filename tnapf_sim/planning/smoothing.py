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
    steps = 2 * max(abs(dr), abs(dc)) + 1
    for t in np.linspace(0.0, 1.0, steps + 1):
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

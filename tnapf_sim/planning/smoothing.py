"""Path post-processing applied alike to every planner's output."""

from __future__ import annotations

import numpy as np

from tnapf_sim.planning._kernel_codes import CORNER_ALLOW_ONE, CORNER_CODES, CORNER_FORBID
from tnapf_sim.planning._kernels_common import cells_in_sight

SMOOTHING = ("none", "shortcut")


def line_is_free(blocked: np.ndarray, a, b, corner_cutting: str = "forbid") -> bool:
    """Whether the straight segment between two points crosses only free cells, under a corner rule.

    Points are ``(row, col)`` with cell centres at integers, so a cell path and a planner's
    continuous polyline (global_planner's) are checked alike. Every cell the segment passes
    through counts (a supercover walk); where it passes exactly through a cell corner, the two
    cells beside the corner must allow a diagonal step there: both free ('forbid', the default,
    so a shortcut never slips between two diagonal obstacles), one ('allow_one') or none
    ('allow'). Between cell centres this is the any-angle planners' line of sight
    (``_kernels_common.cells_in_sight``, which it calls); points outside the grid are not free.
    """
    policy = CORNER_CODES[corner_cutting]
    (r0, c0), (r1, c1) = (float(v) for v in a), (float(v) for v in b)
    rows, cols = blocked.shape
    if all(v.is_integer() for v in (r0, c0, r1, c1)):
        ends = (int(r0), int(c0)), (int(r1), int(c1))
        if not all(0 <= r < rows and 0 <= c < cols for r, c in ends) or blocked[ends[0]]:
            return False
        return bool(cells_in_sight(blocked, *ends[0], *ends[1], policy))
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
    for t in ts:
        r, c = r0 + t * dr, c0 + t * dc
        near_r = sorted({int(np.floor(r + 0.5 - 1e-9)), int(np.floor(r + 0.5 + 1e-9))})
        near_c = sorted({int(np.floor(c + 0.5 - 1e-9)), int(np.floor(c + 0.5 + 1e-9))})
        touched = [(rr, cc) for rr in near_r for cc in near_c]
        if policy != CORNER_FORBID and len(touched) == 4 and dr and dc and 0.0 < t < 1.0:
            # through a corner: the cells behind and ahead are on the segment, the other two beside
            r_back, r_ahead = near_r if dr > 0 else near_r[::-1]
            c_back, c_ahead = near_c if dc > 0 else near_c[::-1]
            beside = [(r_ahead, c_back), (r_back, c_ahead)]
            touched = [(r_back, c_back), (r_ahead, c_ahead)]
            if policy == CORNER_ALLOW_ONE and not any(_free(blocked, cell) for cell in beside):
                return False
        if not all(_free(blocked, cell) for cell in touched):
            return False
    return True


def _free(blocked: np.ndarray, cell: tuple[int, int]) -> bool:
    r, c = cell
    return 0 <= r < blocked.shape[0] and 0 <= c < blocked.shape[1] and not blocked[r, c]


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

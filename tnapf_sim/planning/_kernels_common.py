"""Compiled helpers shared by every search kernel, so all planners pay the same per-cell costs."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.grid.moves import DIRECTIONS
from tnapf_sim.planning._kernel_codes import (  # noqa: F401  (the status codes and HEURISTICS, re-exported)
    BOUND_HIT,
    CORNER_ALLOW,
    CORNER_ALLOW_ONE,
    CORNER_FORBID,
    FOUND,
    HEURISTIC_CHEBYSHEV,
    HEURISTIC_EUCLIDEAN,
    HEURISTIC_MANHATTAN,
    HEURISTIC_OCTILE,
    HEURISTICS,
    NO_PATH,
)

DR = DIRECTIONS[:, 0].copy()
DC = DIRECTIONS[:, 1].copy()
SQRT2 = math.sqrt(2.0)


@njit(cache=True, inline="always")
def heuristic(code: int, r: int, c: int, gr: int, gc: int) -> float:
    dr = abs(r - gr)
    dc = abs(c - gc)
    if code == HEURISTIC_MANHATTAN:
        return float(dr + dc)
    if code == HEURISTIC_OCTILE:
        lo = min(dr, dc)
        return float(max(dr, dc) - lo) + SQRT2 * lo
    if code == HEURISTIC_EUCLIDEAN:
        return math.sqrt(float(dr * dr + dc * dc))
    if code == HEURISTIC_CHEBYSHEV:
        return float(max(dr, dc))
    return 0.0


@njit(cache=True, inline="always")
def step_cost(k: int) -> float:
    # Odd directions are the diagonals (eq. 11: Euclidean distance between cell centres).
    return SQRT2 if k & 1 else 1.0


@njit(cache=True, inline="always")
def diagonal_allowed(blocked: np.ndarray, r: int, c: int, k: int, policy: int) -> bool:
    """Whether the move from (r, c) in direction k obeys the corner-cutting policy."""
    if not (k & 1) or policy == CORNER_ALLOW:
        return True
    a = blocked[r + DR[k], c] != 0
    b = blocked[r, c + DC[k]] != 0
    if policy == CORNER_FORBID:
        return not (a or b)
    return not (a and b)


@njit(cache=True, inline="always")
def direction_towards(r: int, c: int, gr: int, gc: int) -> int:
    """Index of the 8-neighbour direction nearest to the vector from (r, c) to (gr, gc)."""
    ang = math.atan2(float(gr - r), float(gc - c))
    return int(round(ang / (math.pi / 4.0))) % 8


@njit(cache=True, inline="always")
def heap_before(fa: float, ha: float, na: int, fb: float, hb: float, nb: int) -> bool:
    """The open-list order of every search: lower F, then lower H (deeper nodes first), then lower
    cell index (deterministic). Written without branches: F ties are common and unpredictable."""
    return (fa < fb) | ((fa == fb) & ((ha < hb) | ((ha == hb) & (na < nb))))


@njit(cache=True)
def cell_path_shape(path, sr, sc, gr, gc):
    """(straight steps, diagonal steps, monotone) of a cell path: monotone when no step moves away
    from the goal along an axis (against the start-to-goal sign, or at all along an axis on which
    start and goal agree)."""
    sy = (gr > sr) - (gr < sr)
    sx = (gc > sc) - (gc < sc)
    straight = 0
    diagonal = 0
    monotone = True
    for i in range(1, path.shape[0]):
        dy = path[i, 0] - path[i - 1, 0]
        dx = path[i, 1] - path[i - 1, 1]
        moved = abs(dy) + abs(dx)
        if moved == 1:
            straight += 1
        elif moved == 2:
            diagonal += 1
        if (sy == 0 and dy != 0) or dy * sy < 0 or (sx == 0 and dx != 0) or dx * sx < 0:
            monotone = False
    return straight, diagonal, monotone


@njit(cache=True)
def parent_chain(parent, start, goal, w, frame=0):
    """The cells ``(N, 2)`` from ``start`` to ``goal`` following ``parent`` links back from the goal
    (flat indices on a grid ``w`` wide, with ``frame`` cells of border round the map)."""
    count = 1
    v = goal
    while v != start:
        v = parent[v]
        count += 1
    path = np.empty((count, 2), np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        path[i, 0] = v // w - frame
        path[i, 1] = v % w - frame
        if i > 0:
            v = parent[v]
    return path


@njit(cache=True)
def cells_in_sight(blocked, r0, c0, r1, c1, policy):
    """Whether the segment between the centres of (r0, c0) and (r1, c1) is clear under the corner
    rule ``policy``: every cell whose interior it crosses after (r0, c0) is free and, where it passes
    exactly through a cell corner, the two cells beside that corner allow a diagonal step there
    (CORNER_FORBID: both free; CORNER_ALLOW_ONE: one; CORNER_ALLOW: none needed). Exact integer
    arithmetic: the k-th row boundary is crossed at parameter (2k + 1) / (2 |dr|) and the j-th
    column boundary at (2j + 1) / (2 |dc|). Both ends must lie inside the grid."""
    dr = r1 - r0
    dc = c1 - c0
    sr = 1 if dr > 0 else -1
    sc = 1 if dc > 0 else -1
    adr = abs(dr)
    adc = abs(dc)
    r = r0
    c = c0
    k = 0
    j = 0
    while k < adr or j < adc:
        if k < adr and j < adc:
            order = (2 * k + 1) * adc - (2 * j + 1) * adr
        elif k < adr:
            order = -1
        else:
            order = 1
        if order < 0:
            r += sr
            k += 1
        elif order > 0:
            c += sc
            j += 1
        else:  # through the corner shared with the diagonal cell
            side_a = blocked[r + sr, c] != 0
            side_b = blocked[r, c + sc] != 0
            if policy == CORNER_FORBID and (side_a or side_b):
                return False
            if policy == CORNER_ALLOW_ONE and side_a and side_b:
                return False
            r += sr
            c += sc
            k += 1
            j += 1
        if blocked[r, c]:
            return False
    return True

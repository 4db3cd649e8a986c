"""Compiled helpers shared by every search kernel, so all planners pay the same per-cell costs."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.grid.moves import DIRECTIONS

DR = DIRECTIONS[:, 0].copy()
DC = DIRECTIONS[:, 1].copy()
SQRT2 = math.sqrt(2.0)

#: Heuristic codes understood by the kernels.
HEURISTICS = {"zero": 0, "manhattan": 1, "octile": 2, "euclidean": 3, "chebyshev": 4}

#: Kernel status codes.
FOUND = 0
NO_PATH = 1
BOUND_HIT = 2


@njit(cache=True, inline="always")
def heuristic(code: int, r: int, c: int, gr: int, gc: int) -> float:
    dr = abs(r - gr)
    dc = abs(c - gc)
    if code == 1:
        return float(dr + dc)
    if code == 2:
        lo = min(dr, dc)
        return float(max(dr, dc) - lo) + SQRT2 * lo
    if code == 3:
        return math.sqrt(float(dr * dr + dc * dc))
    if code == 4:
        return float(max(dr, dc))
    return 0.0


@njit(cache=True, inline="always")
def step_cost(k: int) -> float:
    # Odd directions are the diagonals (eq. 11: Euclidean distance between cell centres).
    return SQRT2 if k & 1 else 1.0


@njit(cache=True, inline="always")
def diagonal_allowed(blocked: np.ndarray, r: int, c: int, k: int, policy: int) -> bool:
    """Whether the move from (r, c) in direction k obeys the corner-cutting policy."""
    if not (k & 1) or policy == 2:
        return True
    a = blocked[r + DR[k], c] != 0
    b = blocked[r, c + DC[k]] != 0
    if policy == 0:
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

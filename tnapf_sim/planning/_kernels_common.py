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
HEURISTICS = {"zero": 0, "manhattan": 1, "octile": 2, "euclidean": 3}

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
def _before(a: int, b: int, ef: np.ndarray, eh: np.ndarray) -> bool:
    # Order: lower F, then lower H (deeper nodes first), then insertion order (deterministic).
    if ef[a] != ef[b]:
        return ef[a] < ef[b]
    if eh[a] != eh[b]:
        return eh[a] < eh[b]
    return a < b


@njit(cache=True)
def heap_push(heap: np.ndarray, size: int, e: int, ef: np.ndarray, eh: np.ndarray) -> int:
    i = size
    heap[i] = e
    while i > 0:
        p = (i - 1) >> 1
        if _before(heap[i], heap[p], ef, eh):
            heap[i], heap[p] = heap[p], heap[i]
            i = p
        else:
            break
    return size + 1


@njit(cache=True)
def heap_pop(heap: np.ndarray, size: int, ef: np.ndarray, eh: np.ndarray) -> int:
    top = heap[0]
    size -= 1
    heap[0] = heap[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        best = left
        right = left + 1
        if right < size and _before(heap[right], heap[left], ef, eh):
            best = right
        if _before(heap[best], heap[i], ef, eh):
            heap[i], heap[best] = heap[best], heap[i]
            i = best
        else:
            break
    return top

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
def _before(heap, i, f, h, node) -> bool:
    # Order: lower F, then lower H (deeper nodes first), then lower cell index (deterministic).
    if heap[i, 0] != f:
        return heap[i, 0] < f
    if heap[i, 1] != h:
        return heap[i, 1] < h
    return heap[i, 2] < node


@njit(cache=True)
def heap_push(heap, size, f, h, node):
    """Push (f, h, node); one row of a (capacity, 3) float64 array per entry keeps it in one line."""
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if _before(heap, p, f, h, node):
            break
        heap[i, 0] = heap[p, 0]
        heap[i, 1] = heap[p, 1]
        heap[i, 2] = heap[p, 2]
        i = p
    heap[i, 0] = f
    heap[i, 1] = h
    heap[i, 2] = node
    return size + 1


@njit(cache=True)
def heap_pop(heap, size):
    """Remove the first entry; returns its node (the caller decrements its size)."""
    top = int(heap[0, 2])
    size -= 1
    f = heap[size, 0]
    h = heap[size, 1]
    node = heap[size, 2]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and _before(heap, right, heap[child, 0], heap[child, 1], heap[child, 2]):
            child = right
        if not _before(heap, child, f, h, node):
            break
        heap[i, 0] = heap[child, 0]
        heap[i, 1] = heap[child, 1]
        heap[i, 2] = heap[child, 2]
        i = child
    if size > 0:
        heap[i, 0] = f
        heap[i, 1] = h
        heap[i, 2] = node
    return top

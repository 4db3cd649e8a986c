"""Compiled 8-neighbour A* (eq. 9-12) with a binary heap, lazy deletion and no reopening."""

from __future__ import annotations

import numpy as np
from numba import njit

from tnapf_sim.planning._kernels_common import (
    BOUND_HIT,
    DC,
    DR,
    FOUND,
    NO_PATH,
    diagonal_allowed,
    heap_pop,
    heap_push,
    heuristic,
)


@njit(cache=True)
def astar_kernel(blocked, sr, sc, gr, gc, heur, policy, max_expansions, diagonal_cost):
    """Search from (sr, sc) to (gr, gc) on a uint8 mask (non-zero = blocked).

    A closed cell is never reopened: with the consistent heuristics (zero, octile, euclidean) the
    result is optimal; with Manhattan (inconsistent on 8-connected grids) it is the classic
    closed-list A* the paper compares against, whose paths may be longer than optimal.

    Returns:
        (status, path (L, 2), length in cells, evaluations per cell (H, W), cells expanded)
    """
    h, w = blocked.shape
    n = h * w
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    evals = np.zeros(n, np.int32)
    # Without reopening a cell is pushed at most once per improving neighbour: 8 n bounds it.
    cap = 8 * n + 1
    heap = np.empty((cap, 3), np.float64)

    start = sr * w + sc
    goal = gr * w + gc
    g[start] = 0.0
    h0 = heuristic(heur, sr, sc, gr, gc)
    size = heap_push(heap, 0, h0, h0, start)
    expanded = 0
    status = NO_PATH
    while size > 0:
        u = heap_pop(heap, size)
        size -= 1
        if closed[u]:
            continue
        closed[u] = True
        expanded += 1
        if u == goal:
            status = FOUND
            break
        if expanded >= max_expansions:
            status = BOUND_HIT
            break
        ur = u // w
        uc = u - ur * w
        for k in range(8):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w:
                continue
            if blocked[vr, vc] != 0:
                continue
            v = vr * w + vc
            if closed[v]:
                continue
            if not diagonal_allowed(blocked, ur, uc, k, policy):
                continue
            evals[v] += 1
            ng = g[u] + (diagonal_cost if k & 1 else 1.0)
            if ng < g[v]:
                g[v] = ng
                parent[v] = u
                hv = heuristic(heur, vr, vc, gr, gc)
                size = heap_push(heap, size, ng + hv, hv, v)

    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, evals.reshape(h, w), expanded
    count = 1
    v = goal
    while v != start:
        v = parent[v]
        count += 1
    path = np.empty((count, 2), np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        path[i, 0] = v // w
        path[i, 1] = v % w
        v = parent[v]
    return status, path, g[goal], evals.reshape(h, w), expanded

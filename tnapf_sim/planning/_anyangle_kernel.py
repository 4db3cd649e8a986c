"""Compiled Theta* and Lazy Theta* (Nash, Daniel, Koenig, Felner): A* on the 8-neighbour graph whose
nodes may take any earlier node they can see as parent, so paths are polylines between cell centres.

Line of sight (``_kernels_common.cells_in_sight``, which ``smoothing.line_is_free`` shares)
between two cell centres holds when every cell whose interior
the segment crosses is free and, where the segment passes exactly through a cell corner, the two
cells beside that corner satisfy the corner rule as a diagonal step there would ('forbid': both
free; 'allow_one': one; 'allow': none needed). Between diagonal neighbours this is exactly the
8-neighbour move rule, so every grid path is also a legal any-angle path. The test is in exact
integer arithmetic: with the segment from centre to centre, the k-th row boundary is crossed at
parameter (2k + 1) / (2 |dr|) and the j-th column boundary at (2j + 1) / (2 |dc|).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.planning._kernels_common import (
    BOUND_HIT,
    DC,
    DR,
    FOUND,
    NO_PATH,
    diagonal_allowed,
    parent_chain,
)
from tnapf_sim.planning._kernels_common import cells_in_sight as line_of_sight


@njit(cache=True, inline="always")
def _dist(w, a, b):
    ra, ca = a // w, a % w
    rb, cb = b // w, b % w
    return math.sqrt(float((ra - rb) * (ra - rb) + (ca - cb) * (ca - cb)))


@njit(cache=True)
def _push(heap_f, heap_n, size, f, node):
    if size == heap_f.shape[0]:
        grown_f = np.empty(2 * size, np.float64)
        grown_n = np.empty(2 * size, np.int64)
        grown_f[:size] = heap_f
        grown_n[:size] = heap_n
        heap_f, heap_n = grown_f, grown_n
    i = size
    heap_f[i] = f
    heap_n[i] = node
    while i > 0:
        p = (i - 1) >> 1
        if heap_f[p] < heap_f[i] or (heap_f[p] == heap_f[i] and heap_n[p] <= heap_n[i]):
            break
        heap_f[p], heap_f[i] = heap_f[i], heap_f[p]
        heap_n[p], heap_n[i] = heap_n[i], heap_n[p]
        i = p
    return heap_f, heap_n, size + 1


@njit(cache=True)
def _pop(heap_f, heap_n, size):
    top = heap_n[0]
    size -= 1
    heap_f[0] = heap_f[size]
    heap_n[0] = heap_n[size]
    i = 0
    while True:
        a = 2 * i + 1
        if a >= size:
            break
        b = a + 1
        m = a
        if b < size and (heap_f[b] < heap_f[a] or (heap_f[b] == heap_f[a] and heap_n[b] < heap_n[a])):
            m = b
        if heap_f[i] < heap_f[m] or (heap_f[i] == heap_f[m] and heap_n[i] <= heap_n[m]):
            break
        heap_f[m], heap_f[i] = heap_f[i], heap_f[m]
        heap_n[m], heap_n[i] = heap_n[i], heap_n[m]
        i = m
    return top, size


@njit(cache=True)
def theta_star_kernel(blocked, sr, sc, gr, gc, policy, lazy, max_expansions):
    """Theta* (``lazy`` False) or Lazy Theta* (True) from (sr, sc) to (gr, gc), Euclidean H.

    Returns (status, waypoints (N, 2) int64 from start to goal, length in cells, per-cell
    evaluation counts, expansions, line-of-sight checks).
    """
    h, w = blocked.shape
    n = h * w
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    evals = np.zeros((h, w), np.int32)
    heap_f = np.empty(1024, np.float64)
    heap_n = np.empty(1024, np.int64)
    start = sr * w + sc
    goal = gr * w + gc
    g[start] = 0.0
    parent[start] = start
    heap_f, heap_n, size = _push(heap_f, heap_n, 0, _dist(w, start, goal), start)
    expanded = 0
    sight = 0
    status = NO_PATH
    while size > 0:
        u, size = _pop(heap_f, heap_n, size)
        if closed[u]:
            continue  # a stale entry: the cell was reached more cheaply since
        closed[u] = True
        ur, uc = u // w, u % w
        if lazy and parent[u] != u:
            p = parent[u]
            sight += 1
            if not line_of_sight(blocked, p // w, p % w, ur, uc, policy):
                # the assumed parent is hidden: take the best expanded neighbour instead
                best = np.inf
                for k in range(8):
                    vr = ur + DR[k]
                    vc = uc + DC[k]
                    if vr < 0 or vr >= h or vc < 0 or vc >= w or blocked[vr, vc]:
                        continue
                    v = vr * w + vc
                    if not closed[v] or not diagonal_allowed(blocked, vr, vc, (k + 4) % 8, policy):
                        continue
                    cand = g[v] + (math.sqrt(2.0) if k & 1 else 1.0)
                    if cand < best:
                        best = cand
                        parent[u] = v
                g[u] = best
        expanded += 1
        if u == goal:
            status = FOUND
            break
        if expanded >= max_expansions:
            status = BOUND_HIT
            break
        p = parent[u]
        pr, pc = p // w, p % w
        for k in range(8):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or blocked[vr, vc]:
                continue
            if not diagonal_allowed(blocked, ur, uc, k, policy):
                continue
            v = vr * w + vc
            if closed[v]:
                continue
            evals[vr, vc] += 1
            if lazy:
                cand = g[p] + _dist(w, p, v)
                via = p
            else:
                sight += 1
                if p != u and line_of_sight(blocked, pr, pc, vr, vc, policy):
                    cand = g[p] + _dist(w, p, v)
                    via = p
                else:
                    cand = g[u] + (math.sqrt(2.0) if k & 1 else 1.0)
                    via = u
            if cand < g[v]:
                g[v] = cand
                parent[v] = via
                heap_f, heap_n, size = _push(heap_f, heap_n, size, cand + _dist(w, v, goal), v)
    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, evals, expanded, sight
    path = parent_chain(parent, start, goal, w)
    return status, path, g[goal], evals, expanded, sight

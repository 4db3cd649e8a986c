"""Compiled 8-neighbour A* (eq. 9-12): an indexed binary heap with decrease-key, no reopening."""

from __future__ import annotations

import numpy as np
from numba import njit

from tnapf_sim.planning._kernels_common import (
    BOUND_HIT,
    DC,
    DR,
    FOUND,
    NO_PATH,
    heap_before,
    heuristic,
)

# Cell states on the framed grid. g, parent and slot are read only for open cells, so the arrays
# start uninitialised: on Boston_0_256 filling them took 8 % of the search.
_FREE = 0
_BLOCKED = 1
_CLOSED = 2
_OPEN = 3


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
    # The grid gets a frame of blocked cells, so a neighbour needs no bounds test, and is flat, so
    # a neighbour is one add. Flat indices keep the row-major order, so ties break as on the grid.
    fw = w + 2
    n = (h + 2) * fw
    inv_fw = 1.0 / fw
    state = np.full(n, _BLOCKED, np.uint8)
    for r in range(h):
        row = (r + 1) * fw + 1
        for c in range(w):
            if blocked[r, c] == 0:
                state[row + c] = _FREE
    offset = np.empty(8, np.int64)
    for k in range(8):
        offset[k] = DR[k] * fw + DC[k]
    g = np.empty(n)
    parent = np.empty(n, np.int32)
    evals = np.zeros(n, np.int32)
    # The open list: heap slots (F, H, cell) in three arrays, and each open cell's slot.
    # An improved cell moves up in place (decrease-key), so the heap never holds stale entries:
    # lazy deletion popped about 0.6 stale entries per expansion on Boston_0_256.
    hf = np.empty(h * w, np.float64)
    hh = np.empty(h * w, np.float64)
    hn = np.empty(h * w, np.int64)
    slot = np.empty(n, np.int32)

    start = (sr + 1) * fw + sc + 1
    goal = (gr + 1) * fw + gc + 1
    g[start] = 0.0
    h0 = heuristic(heur, sr, sc, gr, gc)
    # The best new cell of the last expansion waits outside the heap: when it beats the heap's
    # top it is the next cell expanded anyway, and it skips a sift to the root and back down.
    cf = h0
    ch = h0
    cn = start
    has_c = True
    state[start] = _OPEN
    size = 0
    expanded = 0
    status = NO_PATH
    # The heap's sift loops are written out here rather than called: a call that takes arrays
    # pays atomic reference-count updates on each, measured at a third of the search time.
    while True:
        if has_c and (size == 0 or heap_before(cf, ch, cn, hf[0], hh[0], hn[0])):
            u = cn
            has_c = False
        else:
            if size == 0:
                break
            u = hn[0]
            if has_c:
                xf = cf
                xh = ch
                xn = cn
                has_c = False
            else:
                size -= 1
                xf = hf[size]
                xh = hh[size]
                xn = hn[size]
            if size > 0:
                i = 0
                while True:
                    child = 2 * i + 1
                    if child >= size:
                        break
                    right = child + 1
                    if right < size and heap_before(
                        hf[right], hh[right], hn[right], hf[child], hh[child], hn[child]
                    ):
                        child = right
                    if not heap_before(hf[child], hh[child], hn[child], xf, xh, xn):
                        break
                    hf[i] = hf[child]
                    hh[i] = hh[child]
                    hn[i] = hn[child]
                    slot[hn[i]] = i
                    i = child
                hf[i] = xf
                hh[i] = xh
                hn[i] = xn
                slot[xn] = i
        state[u] = _CLOSED
        expanded += 1
        if u == goal:
            status = FOUND
            break
        if expanded >= max_expansions:
            status = BOUND_HIT
            break
        # Row by a multiply: exact, since (u + 0.5) / fw is never within rounding of an integer.
        ur = int((u + 0.5) * inv_fw) - 1
        uc = u - (ur + 1) * fw - 1
        gu = g[u]
        for k in range(8):
            v = u + offset[k]
            sv = state[v]
            if sv == _BLOCKED or sv == _CLOSED:
                continue
            if k & 1:
                # The corner-cutting policy (see diagonal_allowed), on the framed grid.
                if policy != 2:
                    a = state[u + DR[k] * fw] == _BLOCKED
                    b = state[u + DC[k]] == _BLOCKED
                    if (a or b) if policy == 0 else (a and b):
                        continue
                ng = gu + diagonal_cost
            else:
                ng = gu + 1.0
            evals[v] += 1
            if sv == _FREE or ng < g[v]:
                g[v] = ng
                parent[v] = u
                hv = heuristic(heur, ur + DR[k], uc + DC[k], gr, gc)
                fv = ng + hv
                if sv == _FREE:
                    state[v] = _OPEN
                    # A new cell either waits outside the heap or, if the waiting one is worse,
                    # takes its place and sends it into the heap.
                    if not has_c:
                        cf = fv
                        ch = hv
                        cn = v
                        has_c = True
                        continue
                    if heap_before(fv, hv, v, cf, ch, cn):
                        cf, fv = fv, cf
                        ch, hv = hv, ch
                        cn, v = v, cn
                    i = size
                    size += 1
                else:
                    i = slot[v]
                while i > 0:
                    p = (i - 1) >> 1
                    if heap_before(hf[p], hh[p], hn[p], fv, hv, v):
                        break
                    hf[i] = hf[p]
                    hh[i] = hh[p]
                    hn[i] = hn[p]
                    slot[hn[i]] = i
                    i = p
                hf[i] = fv
                hh[i] = hv
                hn[i] = v
                slot[v] = i

    cell_evals = evals.reshape(h + 2, fw)[1:-1, 1:-1].copy()
    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, cell_evals, expanded
    count = 1
    v = goal
    while v != start:
        v = parent[v]
        count += 1
    path = np.empty((count, 2), np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        r = v // fw
        path[i, 0] = r - 1
        path[i, 1] = v - r * fw - 1
        v = parent[v]
    return status, path, g[goal], cell_evals, expanded

"""Compiled 8-neighbour A* (eq. 9-12): a binary heap with decrease-key over F bands, no reopening."""

from __future__ import annotations

import numpy as np
from numba import njit

from tnapf_sim.planning._kernel_codes import CORNER_ALLOW, CORNER_FORBID
from tnapf_sim.planning._kernels_common import (
    BOUND_HIT,
    DC,
    DR,
    FOUND,
    NO_PATH,
    heap_before,
    heuristic,
    parent_chain,
)

# Cell states on the framed grid. g, parent and slot are read only for open cells, so the arrays
# start uninitialised: on Boston_0_256 filling them took 8 % of the search.
_FREE = 0
_BLOCKED = 1
_CLOSED = 2
_OPEN = 3


# The open list on maps of more than this many cells (frame included) is a heap of the lowest F
# band and unsorted lists of the later ones; on smaller maps the bands' bookkeeping cost more than
# it saved (3-10 % slower on Table 1's 20 x 20 maps), so there the heap holds every open cell.
_BANDED_CELLS = 16384
# Bands per unit of F: 16 to 64 were within 5 % of each other on Boston_0_256 and the random map.
_BANDS_PER_CELL = 32.0


@njit(cache=True)
def _drop_dead(head, pn, pnext):
    """Unlinks the dead entries (a cell whose F has dropped since) from every band's list and
    returns them as a free list. Raises when none is dead: the pool holds one entry per cell, more
    than there can be open cells, so that means a pool given too small."""
    free_e = -1
    for b in range(head.shape[0]):
        prev = -1
        e = head[b]
        while e >= 0:
            nxt = pnext[e]
            if pn[e] < 0:
                if prev < 0:
                    head[b] = nxt
                else:
                    pnext[prev] = nxt
                pnext[e] = free_e
                free_e = e
            else:
                prev = e
            e = nxt
    if free_e < 0:
        raise ValueError("A* band pool exhausted: more open cells than pool entries")
    return free_e


@njit(cache=True)
def astar_kernel(blocked, sr, sc, gr, gc, heur, policy, max_expansions, diagonal_cost, pool_entries):
    """Search from (sr, sc) to (gr, gc) on a uint8 mask (non-zero = blocked).

    A closed cell is never reopened: with the consistent heuristics (zero, octile, euclidean) the
    result is optimal; with Manhattan (inconsistent on 8-connected grids) it is the classic
    closed-list A* the paper compares against, whose paths may be longer than optimal.

    The open list pops in the one strict order (lower F, then lower H, then lower cell index), so
    its structure changes the time, never the cells expanded. ``pool_entries`` sizes the bands'
    entry pool (0: one per cell, always enough; tests pass less to exercise its reuse).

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
            # without a branch: 0.07 ms instead of 0.64 ms on a 1024 x 1024 grid
            state[row + c] = _BLOCKED if blocked[r, c] != 0 else _FREE
    offset = np.empty(8, np.int64)
    for k in range(8):
        offset[k] = DR[k] * fw + DC[k]
    g = np.empty(n)
    parent = np.empty(n, np.int32)
    evals = np.zeros(n, np.int32)
    # The heap: slots (F, H, cell) in three arrays, and each open cell's slot. An improved cell
    # moves up in place (decrease-key), so the heap never holds stale entries: lazy deletion popped
    # about 0.6 stale entries per expansion on Boston_0_256.
    hf = np.empty(h * w, np.float64)
    hh = np.empty(h * w, np.float64)
    hn = np.empty(h * w, np.int64)
    # slot >= 0: the cell's heap slot; slot < 0: -(entry + 1), its entry in a band's list.
    slot = np.empty(n, np.int32)
    # The heap holds the open cells of the bands up to ``cur`` only; each later band of F (width
    # 1 / kb) is an unsorted list in a ring of bands, to be heaped when the heap runs dry. One
    # step raises F by at most rise (its cost plus the heuristic's change, 2 at most), so the ring
    # spans every band a cell can be put in. The heap is smaller, and a cell that waits in a list
    # costs a push instead of a sift: 0.77x the time of one heap on Boston_0_256, 0.87x on the
    # 1024 x 1024 random map, the same expansions.
    rise = max(1.0, diagonal_cost) + 2.0
    kb = min(_BANDS_PER_CELL, 4096.0 / rise) if n > _BANDED_CELLS else 0.0
    nb = 1
    while nb < int(rise * kb) + 3:
        nb *= 2
    mask = nb - 1
    head = np.full(nb, -1, np.int64)
    # The lists' entries (F, H, cell, next); an improved cell leaves its old entry dead (cell -1),
    # and entries are reused once their band is heaped.
    cap = (pool_entries if pool_entries > 0 else n) if kb > 0 else 1
    pf = np.empty(cap, np.float64)
    ph = np.empty(cap, np.float64)
    pn = np.empty(cap, np.int64)
    pnext = np.empty(cap, np.int64)
    used = 0
    free_e = -1
    listed = 0

    start = (sr + 1) * fw + sc + 1
    goal = (gr + 1) * fw + gc + 1
    g[start] = 0.0
    h0 = heuristic(heur, sr, sc, gr, gc)
    cf = h0
    ch = h0
    cn = start
    has_c = True
    cur = int(h0 * kb)  # every list holds a band after cur
    state[start] = _OPEN
    size = 0
    expanded = 0
    status = NO_PATH
    # The best new cell of the last expansion waits outside the heap: when it beats the heap's
    # top it is the next cell expanded anyway, and it skips a sift to the root and back down.
    # The heap's sift loops and the lists' pushes are written out here rather than called: a call
    # that takes arrays pays atomic reference-count updates on each, measured at a third of the
    # search time (an inlined helper for the push made the whole search 1.2-1.5x slower).
    while True:
        # The heap ran dry: heap the next band that has cells, unless the waiting cell comes first.
        while size == 0 and listed > 0:
            bc = int(cf * kb) if has_c else cur + nb
            b = cur + 1
            while b < bc and head[b & mask] < 0:
                b += 1
            if b > bc or b >= cur + nb or head[b & mask] < 0:
                break
            cur = b
            e = head[b & mask]
            head[b & mask] = -1
            while e >= 0:
                nxt = pnext[e]
                v = pn[e]
                if v >= 0:
                    hf[size] = pf[e]
                    hh[size] = ph[e]
                    hn[size] = v
                    slot[v] = size
                    size += 1
                    listed -= 1
                pnext[e] = free_e
                free_e = e
                e = nxt
            for top in range(size // 2 - 1, -1, -1):  # Floyd's heap construction
                xf = hf[top]
                xh = hh[top]
                xn = hn[top]
                i = top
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
        if size == 0 and has_c:
            # The waiting cell is next, and every band before its own is empty: without this, a run
            # of waiting cells on open ground would leave cur behind and the ring would wrap.
            cur = max(cur, int(cf * kb) - 1)
        if has_c and (size == 0 or heap_before(cf, ch, cn, hf[0], hh[0], hn[0])):
            u = cn
            has_c = False
        else:
            if size == 0:
                break
            u = hn[0]
            if has_c and int(cf * kb) <= cur:
                xf = cf
                xh = ch
                xn = cn
                has_c = False
            else:
                if has_c:
                    # the waiting cell belongs to a later band
                    if free_e < 0 and used == cap:
                        free_e = _drop_dead(head, pn, pnext)
                    if free_e >= 0:
                        e = free_e
                        free_e = pnext[e]
                    else:
                        e = used
                        used += 1
                    bq = int(cf * kb) & mask
                    pf[e] = cf
                    ph[e] = ch
                    pn[e] = cn
                    pnext[e] = head[bq]
                    head[bq] = e
                    slot[cn] = -(e + 1)
                    listed += 1
                    has_c = False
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
                if policy != CORNER_ALLOW:
                    side_r = state[u + DR[k] * fw] == _BLOCKED
                    side_c = state[u + DC[k]] == _BLOCKED
                    if (side_r or side_c) if policy == CORNER_FORBID else (side_r and side_c):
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
                    if not has_c:
                        cf = fv
                        ch = hv
                        cn = v
                        has_c = True
                        continue
                    # A new cell either waits outside the heap or, if the waiting one is worse,
                    # takes its place and sends it on.
                    if heap_before(fv, hv, v, cf, ch, cn):
                        cf, fv = fv, cf
                        ch, hv = hv, ch
                        cn, v = v, cn
                    i = -1
                else:
                    i = slot[v]
                    if i < 0:
                        pn[-i - 1] = -1  # its list entry is dead; the cell goes where its new F belongs
                        listed -= 1
                if i < 0:
                    band = int(fv * kb)
                    if band > cur:
                        if free_e < 0 and used == cap:
                            free_e = _drop_dead(head, pn, pnext)
                        if free_e >= 0:
                            e = free_e
                            free_e = pnext[e]
                        else:
                            e = used
                            used += 1
                        bq = band & mask
                        pf[e] = fv
                        ph[e] = hv
                        pn[e] = v
                        pnext[e] = head[bq]
                        head[bq] = e
                        slot[v] = -(e + 1)
                        listed += 1
                        continue
                    i = size
                    size += 1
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
    return status, parent_chain(parent, start, goal, fw, 1), g[goal], cell_evals, expanded

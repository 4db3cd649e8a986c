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
from tnapf_sim.planning._workspace import buffer

# Cell states on the framed grid. g, parent and slot are read only for open cells, so the arrays
# start uninitialised: on Boston_0_256 filling them took 8 % of the search.
_FREE = 0
_BLOCKED = 1
_CLOSED = 2
_OPEN = 3


# The open list on maps of more than this many cells (frame included) is a heap of the lowest F
# band and unsorted lists of the later ones; on smaller maps one heap holds every open cell. The
# bands once cost 3-10 % on Table 1's 20 x 20 maps, when their pool was allocated on every call;
# from the kept buffer, forced onto those maps, they took 0.95-1.01x the single heap's time, and
# on den312d (81 x 65) they took the search from 1.03x to 0.85-0.93x pyastar2d's time, on arena
# (49 x 49) from 0.42x to 0.37-0.40x.
_BANDED_CELLS = 1024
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
def pool_capacity(h, w, pool_entries):
    """Entries in the bands' pool: one per framed cell unless ``pool_entries`` says fewer, and
    none to speak of on a map small enough for a single heap."""
    n = (h + 2) * (w + 2)
    if n <= _BANDED_CELLS:
        return 1
    return pool_entries if pool_entries > 0 else n


@njit(cache=True)
def work_bytes(h, w, pool_entries):
    """The scratch :func:`astar_kernel` carves from its ``work`` buffer on an ``h`` x ``w`` map
    (the kernel checks its buffer against this, so the two cannot disagree)."""
    n = (h + 2) * (w + 2)
    return 8 * n + 24 * h * w + 32 * pool_capacity(h, w, pool_entries) + 9 * n


def astar(blocked, sr, sc, gr, gc, heur, policy, max_expansions, diagonal_cost, pool_entries=0):
    """:func:`astar_kernel` with this thread's kept scratch buffer."""
    h, w = blocked.shape
    work = buffer("astar", work_bytes(h, w, pool_entries))
    return astar_kernel(
        blocked, sr, sc, gr, gc, heur, policy, max_expansions, diagonal_cost, pool_entries, work
    )


@njit(cache=True)
def astar_kernel(blocked, sr, sc, gr, gc, heur, policy, max_expansions, diagonal_cost, pool_entries, work):
    """Search from (sr, sc) to (gr, gc) on a uint8 mask (non-zero = blocked).

    A closed cell is never reopened: with the consistent heuristics (zero, octile, euclidean) the
    result is optimal; with Manhattan (inconsistent on 8-connected grids) it is the classic
    closed-list A* the paper compares against, whose paths may be longer than optimal.

    The open list pops in the one strict order (lower F, then lower H, then lower cell index), so
    its structure changes the time, never the cells expanded. ``pool_entries`` sizes the bands'
    entry pool (0: one per cell, always enough; tests pass less to exercise its reuse). ``work``
    is a uint8 buffer of at least :func:`work_bytes` bytes, whatever it holds: every array carved
    from it is written before it is read.

    Returns:
        (status, path (L, 2), length in cells, evaluations per cell (H, W), cells expanded,
        cells evaluated at least once: the start is opened, never evaluated)
    """
    h, w = blocked.shape
    # The grid gets a frame of blocked cells, so a neighbour needs no bounds test, and is flat, so
    # a neighbour is one add. Flat indices keep the row-major order, so ties break as on the grid.
    fw = w + 2
    n = (h + 2) * fw
    m = h * w
    inv_fw = 1.0 / fw
    rise = max(1.0, diagonal_cost) + 2.0
    kb = min(_BANDS_PER_CELL, 4096.0 / rise) if n > _BANDED_CELLS else 0.0
    cap = pool_capacity(h, w, pool_entries)  # 1 when kb is 0
    # The scratch, from the kept buffer (see work_bytes): the 8-byte arrays first, so every view is
    # aligned to its item.
    if work.size < work_bytes(h, w, pool_entries):
        raise ValueError("A* work buffer smaller than work_bytes()")
    o = 0
    g = work[o : o + 8 * n].view(np.float64)
    o += 8 * n
    # The heap: slots (F, H, cell) in three arrays, and each open cell's slot. An improved cell
    # moves up in place (decrease-key), so the heap never holds stale entries: lazy deletion popped
    # about 0.6 stale entries per expansion on Boston_0_256.
    hf = work[o : o + 8 * m].view(np.float64)
    o += 8 * m
    hh = work[o : o + 8 * m].view(np.float64)
    o += 8 * m
    hn = work[o : o + 8 * m].view(np.int64)
    o += 8 * m
    # The lists' entries (F, H, cell, next); an improved cell leaves its old entry dead (cell -1),
    # and entries are reused once their band is heaped.
    pf = work[o : o + 8 * cap].view(np.float64)
    o += 8 * cap
    ph = work[o : o + 8 * cap].view(np.float64)
    o += 8 * cap
    pn = work[o : o + 8 * cap].view(np.int64)
    o += 8 * cap
    pnext = work[o : o + 8 * cap].view(np.int64)
    o += 8 * cap
    parent = work[o : o + 4 * n].view(np.int32)
    o += 4 * n
    # slot >= 0: the cell's heap slot; slot < 0: -(entry + 1), its entry in a band's list.
    slot = work[o : o + 4 * n].view(np.int32)
    o += 4 * n
    state = work[o : o + n]
    state[: fw + 1] = _BLOCKED
    for r in range(h):
        row = (r + 1) * fw + 1
        for c in range(w):
            # without a branch: 0.07 ms instead of 0.64 ms on a 1024 x 1024 grid
            state[row + c] = _BLOCKED if blocked[r, c] != 0 else _FREE
        state[row + w] = _BLOCKED  # this row's right frame cell and the next row's left one
        state[row + w + 1] = _BLOCKED
    state[n - fw :] = _BLOCKED
    offset = np.empty(8, np.int64)
    uoffset = np.empty(8, np.int64)
    for k in range(8):
        offset[k] = DR[k] * fw + DC[k]
        uoffset[k] = DR[k] * w + DC[k]
    # Counted on the map without its frame, so it is returned as it is.
    evals = np.zeros(m, np.int32)
    # The heap holds the open cells of the bands up to ``cur`` only; each later band of F (width
    # 1 / kb) is an unsorted list in a ring of bands, to be heaped when the heap runs dry. One
    # step raises F by at most rise (its cost plus the heuristic's change, 2 at most), so the ring
    # spans every band a cell can be put in. The heap is smaller, and a cell that waits in a list
    # costs a push instead of a sift: 0.77x the time of one heap on Boston_0_256, 0.87x on the
    # 1024 x 1024 random map, the same expansions.
    nb = 1
    while nb < int(rise * kb) + 3:
        nb *= 2
    mask = nb - 1
    head = np.full(nb, -1, np.int64)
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
    opened = 0  # a cell is evaluated first when it is opened, so these are the cells evaluated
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
        uu = ur * w + uc  # u on the unframed map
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
            evals[uu + uoffset[k]] += 1
            if sv == _FREE or ng < g[v]:
                g[v] = ng
                parent[v] = u
                hv = heuristic(heur, ur + DR[k], uc + DC[k], gr, gc)
                fv = ng + hv
                if sv == _FREE:
                    state[v] = _OPEN
                    opened += 1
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

    cell_evals = evals.reshape(h, w)
    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, cell_evals, expanded, opened
    return status, parent_chain(parent, start, goal, fw, 1), g[goal], cell_evals, expanded, opened

"""Compiled TNAPF search: obstacle processing, attraction-only potential field, three-neighbour A*.

docs/algorithm.md states every rule below next to the paper's equation numbers; the comments here
only say why a line is the way it is.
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
    SQRT2,
    diagonal_allowed,
    direction_towards,
    heap_before,
    heuristic,
    step_cost,
)

#: Indices of the counters array returned by :func:`tnapf_kernel`.
COUNTERS = (
    "potential_field_steps",
    "three_neighbor_searches",
    "three_neighbor_expansions",
    "rotations",
    "full_expansion_fallbacks",
    "regions_processed",
    "rectangles_filled",
    "rectangles_rejected_cover",
    "rectangles_rejected_cut",
    "attraction_blocked",
    "loops_removed",
    "iterations",
    "nodes_paper",
    "chain_backoffs",
)
(
    _APF,
    _TN_SEARCHES,
    _TN_EXPANSIONS,
    _ROT,
    _FALLBACK,
    _REG,
    _FILLED,
    _REJ_COVER,
    _REJ_CUT,
    _APF_BLOCKED,
    _LOOPS,
    _ITER,
    _PAPER,
    _BACKOFF,
) = range(14)

# How much wider than a rectangle the windows are in which its free ring cells must connect for
# the cheap "cannot cut a passage" tests. Any widths give the same fills (a failed test falls back
# to a reachability search, and a passed one implies reachability), so they are fixed: with whole
# regions a window as wide as the region's own would be a map-wide search for every rectangle.
_RING_PADS = (5, 40)

# Three-neighbour candidates relative to the pose direction: along it first, then left, then
# right, so equal F values are broken the same way on every run.
_CANDIDATE_OFFSETS = np.array([0, 1, 7], dtype=np.int64)


@njit(cache=True)
def _first_blocked_on_line(work, r0, c0, r1, c1):
    """First cell after (r0, c0) on the Bresenham line to (r1, c1) that is blocked, or (-1, -1)."""
    dx = abs(c1 - c0)
    dy = -abs(r1 - r0)
    sx = 1 if c0 < c1 else -1
    sy = 1 if r0 < r1 else -1
    err = dx + dy
    c = c0
    r = r0
    while not (c == c1 and r == r1):
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            c += sx
        if e2 <= dx:
            err += dx
            r += sy
        if work[r, c] != 0:
            return r, c
    return -1, -1


@njit(cache=True)
def _supercover_line(r0, c0, r1, c1, out_r, out_c):
    """Every cell after (r0, c0) that the segment between the two cell centres passes through.

    Where the segment runs exactly through a cell corner, both cells beside the corner are taken
    too: the line touches them, and a robot on it would clip them. Returns the number of cells.
    """
    nr = abs(r1 - r0)
    nc = abs(c1 - c0)
    sr = 1 if r1 > r0 else -1
    sc = 1 if c1 > c0 else -1
    r = r0
    c = c0
    ir = 0
    ic = 0
    m = 0
    while ir < nr or ic < nc:
        # Which cell edge the segment crosses next: compare (ic + 1/2) / nc with (ir + 1/2) / nr.
        decision = (1 + 2 * ic) * nr - (1 + 2 * ir) * nc
        if decision == 0:
            out_r[m] = r
            out_c[m] = c + sc
            out_r[m + 1] = r + sr
            out_c[m + 1] = c
            m += 2
            r += sr
            c += sc
            ir += 1
            ic += 1
        elif decision < 0:
            c += sc
            ic += 1
        else:
            r += sr
            ir += 1
        out_r[m] = r
        out_c[m] = c
        m += 1
    return m


@njit(cache=True)
def _grow_region(original, processed, sr, sc, radius, stack_r, stack_c):
    """8-neighbour depth-first growth (Algorithm I) from a seed, confined to a local window.

    Returns the bounding box (r0, r1, c0, c1) of the grown cells, which are marked processed.
    """
    h, w = original.shape
    wr0 = max(sr - radius, 0)
    wr1 = min(sr + radius, h - 1)
    wc0 = max(sc - radius, 0)
    wc1 = min(sc + radius, w - 1)
    r0, r1, c0, c1 = sr, sr, sc, sc
    top = 0
    stack_r[0] = sr
    stack_c[0] = sc
    processed[sr, sc] = True
    top = 1
    while top > 0:
        top -= 1
        r = stack_r[top]
        c = stack_c[top]
        r0 = min(r0, r)
        r1 = max(r1, r)
        c0 = min(c0, c)
        c1 = max(c1, c)
        for k in range(8):
            nr = r + DR[k]
            nc = c + DC[k]
            if nr < wr0 or nr > wr1 or nc < wc0 or nc > wc1:
                continue
            if original[nr, nc] != 0 and not processed[nr, nc]:
                processed[nr, nc] = True
                stack_r[top] = nr
                stack_c[top] = nc
                top += 1
    return r0, r1, c0, c1


@njit(cache=True)
def _ring_cell_free(work, r, c):
    h, w = work.shape
    return 0 <= r < h and 0 <= c < w and work[r, c] == 0


@njit(cache=True)
def _ring_free_runs(work, r0, r1, c0, c1):
    """Number of runs of free cells on the closed ring of cells around the rectangle.

    The ring is a 4-connected cycle; with at most one free run, any path that crossed the rectangle
    can walk around it instead, so filling the rectangle cannot cut a passage.
    """
    length = 2 * (r1 - r0 + 1) + 2 * (c1 - c0 + 1) + 4
    ring = np.empty(length, np.bool_)
    i = 0
    for c in range(c0 - 1, c1 + 2):
        ring[i] = _ring_cell_free(work, r0 - 1, c)
        i += 1
    for r in range(r0, r1 + 2):
        ring[i] = _ring_cell_free(work, r, c1 + 1)
        i += 1
    for c in range(c1, c0 - 2, -1):
        ring[i] = _ring_cell_free(work, r1 + 1, c)
        i += 1
    for r in range(r1, r0 - 1, -1):
        ring[i] = _ring_cell_free(work, r, c0 - 1)
        i += 1
    runs = 0
    free_cells = 0
    for j in range(length):
        if ring[j]:
            free_cells += 1
            if not ring[j - 1]:  # j - 1 == -1 wraps to the last cell: the ring is cyclic
                runs += 1
    if runs == 0 and free_cells > 0:
        runs = 1
    return runs


@njit(cache=True)
def _ring_connected_nearby(work, r0, r1, c0, c1, pad, eight, queue, mark, stamp):
    """Whether all free ring cells around the rectangle connect within a window ``pad`` cells wider.

    Sufficient for a safe fill (any path through the rectangle can then go round it) and cheap,
    so the map-wide search is needed only when this fails.
    """
    h, w = work.shape
    wr0 = max(r0 - pad, 0)
    wr1 = min(r1 + pad, h - 1)
    wc0 = max(c0 - pad, 0)
    wc1 = min(c1 + pad, w - 1)
    tail = 0
    for r in range(r0 - 1, r1 + 2):
        for c in range(c0 - 1, c1 + 2):
            on_ring = r == r0 - 1 or r == r1 + 1 or c == c0 - 1 or c == c1 + 1
            if on_ring and _ring_cell_free(work, r, c):
                if tail == 0:
                    queue[0] = r * w + c
                    mark[queue[0]] = stamp
                    tail = 1
    head = 0
    step = 1 if eight else 2
    while head < tail:
        u = queue[head]
        head += 1
        ur = u // w
        uc = u - ur * w
        for k in range(0, 8, step):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < wr0 or vr > wr1 or vc < wc0 or vc > wc1 or work[vr, vc] != 0:
                continue
            v = vr * w + vc
            if mark[v] != stamp:
                mark[v] = stamp
                queue[tail] = v
                tail += 1
    for r in range(r0 - 1, r1 + 2):
        for c in range(c0 - 1, c1 + 2):
            on_ring = r == r0 - 1 or r == r1 + 1 or c == c0 - 1 or c == c1 + 1
            if on_ring and _ring_cell_free(work, r, c) and mark[r * w + c] != stamp:
                return False
    return True


@njit(cache=True)
def _reachable(work, sr, sc, gr, gc, eight, queue, mark, stamp):
    """Breadth-first reachability on the working grid; ``mark == stamp`` flags this call's visits."""
    h, w = work.shape
    head = 0
    tail = 1
    queue[0] = sr * w + sc
    mark[queue[0]] = stamp
    goal = gr * w + gc
    step = 1 if eight else 2  # even directions are the four orthogonal ones
    while head < tail:
        u = queue[head]
        head += 1
        if u == goal:
            return True
        ur = u // w
        uc = u - ur * w
        for k in range(0, 8, step):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or work[vr, vc] != 0:
                continue
            v = vr * w + vc
            if mark[v] != stamp:
                mark[v] = stamp
                queue[tail] = v
                tail += 1
    return False


@njit(cache=True)
def _reachable_greedy(work, sr, sc, gr, gc, eight, heap_n, heap_key, mark, stamp):
    """Whether (gr, gc) is reachable from (sr, sc) on the working grid: a greedy best-first search
    (nearest to the goal first), which on open maps reaches the goal after a sliver of the cells
    a breadth-first search would visit. ``mark == stamp`` flags this call's visits."""
    h, w = work.shape
    goal = gr * w + gc
    size = 1
    heap_n[0] = sr * w + sc
    heap_key[0] = 0.0
    mark[heap_n[0]] = stamp
    step = 1 if eight else 2
    while size > 0:
        u = heap_n[0]
        if u == goal:
            return True
        size -= 1
        xn = heap_n[size]
        xk = heap_key[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                child += 1
            if heap_key[child] >= xk:
                break
            heap_n[i] = heap_n[child]
            heap_key[i] = heap_key[child]
            i = child
        heap_n[i] = xn
        heap_key[i] = xk
        ur = u // w
        uc = u - ur * w
        for k in range(0, 8, step):
            vr = ur + DR[k]
            vc = uc + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or work[vr, vc] != 0:
                continue
            v = vr * w + vc
            if mark[v] == stamp:
                continue
            mark[v] = stamp
            key = float(max(abs(vr - gr), abs(vc - gc)))
            i = size
            size += 1
            while i > 0:
                p = (i - 1) >> 1
                if heap_key[p] <= key:
                    break
                heap_n[i] = heap_n[p]
                heap_key[i] = heap_key[p]
                i = p
            heap_n[i] = v
            heap_key[i] = key
    return False


@njit(cache=True)
def _process_region(
    original,
    work,
    processed,
    virtual,
    switching,
    on_path,
    seed_r,
    seed_c,
    cr,
    cc,
    gr,
    gc,
    radius,
    margin,
    use_rectangles,
    policy,
    counters,
    scratch_r,
    scratch_c,
    queue,
    mark,
    stamp,
    heap_key,
):
    """Algorithm I and eq. 7-8 for one local region, plus its switching area. Returns the stamp."""
    h, w = original.shape
    r0, r1, c0, c1 = _grow_region(original, processed, seed_r, seed_c, radius, scratch_r, scratch_c)
    counters[_REG] += 1
    if use_rectangles:
        covers = r0 <= gr <= r1 and c0 <= gc <= c1
        for r in range(r0, r1 + 1):
            if covers:
                break
            for c in range(c0, c1 + 1):
                if on_path[r, c]:
                    covers = True
                    break
        if covers:
            counters[_REJ_COVER] += 1
        else:
            filled = 0
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    if work[r, c] == 0:
                        work[r, c] = 1
                        scratch_r[filled] = r
                        scratch_c[filled] = c
                        filled += 1
            safe = True
            if filled > 0 and _ring_free_runs(work, r0, r1, c0, c1) > 1:
                # Cheap sufficient tests in growing windows first, then the exact one.
                safe = False
                for pad in _RING_PADS:
                    stamp += 1
                    if _ring_connected_nearby(work, r0, r1, c0, c1, pad, policy == 2, queue, mark, stamp):
                        safe = True
                        break
                if not safe:
                    stamp += 1
                    safe = _reachable_greedy(work, cr, cc, gr, gc, policy == 2, queue, heap_key, mark, stamp)
            if safe:
                for i in range(filled):
                    virtual[scratch_r[i], scratch_c[i]] = 1
                counters[_FILLED] += 1
            else:
                for i in range(filled):
                    work[scratch_r[i], scratch_c[i]] = 0
                counters[_REJ_CUT] += 1
    for r in range(max(r0 - margin, 0), min(r1 + margin, h - 1) + 1):
        for c in range(max(c0 - margin, 0), min(c1 + margin, w - 1) + 1):
            switching[r, c] = True
    return stamp


@njit(cache=True)
def _euclid(r, c, gr, gc):
    return math.sqrt(float((r - gr) * (r - gr) + (c - gc) * (c - gc)))


@njit(cache=True)
def _append(buf, length, r, c):
    """Append (r, c) to a growable (capacity, 2) buffer; returns the (possibly new) buffer."""
    if length == buf.shape[0]:
        bigger = np.empty((2 * buf.shape[0], 2), np.int64)
        bigger[:length] = buf[:length]
        buf = bigger
    buf[length, 0] = r
    buf[length, 1] = c
    return buf


@njit(cache=True)
def _remove_loops(buf, length, n_cells, width):
    """Cut every loop from a cell path (a later visit of a cell drops the cells in between)."""
    pos = np.full(n_cells, -1, np.int64)
    out = np.empty((length, 2), np.int64)
    m = 0
    loops = 0
    for i in range(length):
        v = buf[i, 0] * width + buf[i, 1]
        if pos[v] >= 0:
            for j in range(pos[v] + 1, m):
                pos[out[j, 0] * width + out[j, 1]] = -1
            m = pos[v] + 1
            loops += 1
        else:
            out[m, 0] = buf[i, 0]
            out[m, 1] = buf[i, 1]
            pos[v] = m
            m += 1
    return out[:m].copy(), loops


@njit(cache=True)
def _cut_adjacent_loops(path, work, policy, n_cells, width):
    """Cut every loop that brings the path back next to a cell it has passed.

    From each kept cell the path goes straight to the last later cell that is a legal 8-neighbour
    of it, dropping the cells in between. The path has no repeated cell (see _remove_loops), so
    each cell's position is unique. Returns the new path and how many loops were cut.
    """
    length = path.shape[0]
    pos = np.full(n_cells, -1, np.int64)
    for i in range(length):
        pos[path[i, 0] * width + path[i, 1]] = i
    h = work.shape[0]
    out = np.empty((length, 2), np.int64)
    m = 0
    cuts = 0
    i = 0
    while True:
        r = path[i, 0]
        c = path[i, 1]
        out[m, 0] = r
        out[m, 1] = c
        m += 1
        if i == length - 1:
            break
        best = i + 1
        for k in range(8):
            nr = r + DR[k]
            nc = c + DC[k]
            if nr < 0 or nr >= h or nc < 0 or nc >= width:
                continue
            j = pos[nr * width + nc]
            if j > best and diagonal_allowed(work, r, c, k, policy):
                best = j
        if best > i + 1:
            cuts += 1
        i = best
    return out[:m].copy(), cuts


@njit(cache=True)
def _three_neighbor_search(
    work,
    switching,
    er,
    ec,
    gr,
    gc,
    heur,
    policy,
    search_id,
    searched,
    g,
    parent,
    deferred,
    hf,
    hh,
    hn,
    evals,
    counters,
    max_iter,
    exit_nearer,
):
    """Three-neighbour A* from the entry cell until it leaves the switching area nearer the goal.

    Each expanded cell generates only the cell along its pose vector (towards the goal) and that
    cell's two neighbours; when all three are blocked or already searched, the pose vector turns
    90 degrees counter-clockwise (up to three times). Should the open list run dry, every expanded
    cell is expanded again with all eight neighbours, which makes the search complete.

    The open list is the A* kernel's (same order, same heap, sift loops written out for the same
    reason, the best new cell waiting outside the heap); a cell is generated at most once per
    search, so it needs no slot index.

    Returns the cell index where the search ended (goal or exit), -1 if none, -2 on the bound.
    """
    h, w = work.shape
    entry = er * w + ec
    d_entry = _euclid(er, ec, gr, gc)
    searched[entry] = search_id
    g[entry] = 0.0
    parent[entry] = -1
    h0 = heuristic(heur, er, ec, gr, gc)
    cf = h0
    ch = h0
    cn = entry
    has_c = True
    size = 0
    n_deferred = 0
    counters[_TN_SEARCHES] += 1
    u = entry
    k0 = 0
    while True:
        # Either one cell taken from the open list, to be expanded by up to four groups of three
        # candidates, or (the fallback) every cell expanded so far, one group of eight each.
        fallback = size == 0 and not has_c
        if fallback:
            if n_deferred == 0:
                return -1
            counters[_FALLBACK] += 1
            n_groups = n_deferred
            group_size = 8
        else:
            if counters[_ITER] >= max_iter:
                return -2
            counters[_ITER] += 1
            if has_c and (size == 0 or heap_before(cf, ch, cn, hf[0], hh[0], hn[0])):
                u = cn
                has_c = False
            else:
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
                        i = child
                    hf[i] = xf
                    hh[i] = xh
                    hn[i] = xn
            ur = u // w
            uc = u - ur * w
            counters[_TN_EXPANSIONS] += 1
            if ur == gr and uc == gc:
                return u
            if (
                u != entry
                and not switching[ur, uc]
                and (not exit_nearer or _euclid(ur, uc, gr, gc) < d_entry)
            ):
                return u
            deferred[n_deferred] = u
            n_deferred += 1
            k0 = direction_towards(ur, uc, gr, gc)
            n_groups = 4
            group_size = 3
        for group in range(n_groups):
            if fallback:
                u = deferred[group]
            ur = u // w
            uc = u - ur * w
            g_u = g[u]
            any_new = False
            counters[_PAPER] += group_size  # the paper counts every cell of a group it looks at
            for j in range(group_size):
                k = j if fallback else (k0 + 2 * group + _CANDIDATE_OFFSETS[j]) % 8
                vr = ur + DR[k]
                vc = uc + DC[k]
                if vr < 0 or vr >= h or vc < 0 or vc >= w or work[vr, vc] != 0:
                    continue
                v = vr * w + vc
                if searched[v] == search_id:
                    continue
                if (k & 1) and policy != 2:
                    # The corner-cutting policy (see diagonal_allowed), written out as in A*.
                    a = work[vr, uc] != 0
                    b = work[ur, vc] != 0
                    if (a or b) if policy == 0 else (a and b):
                        continue
                searched[v] = search_id
                evals[vr, vc] += 1
                gv = g_u + (SQRT2 if k & 1 else 1.0)
                g[v] = gv
                parent[v] = u
                hv = heuristic(heur, vr, vc, gr, gc)
                fv = gv + hv
                any_new = True
                # As in A*: a new cell waits outside the heap, or displaces a worse waiting one.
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
                while i > 0:
                    p = (i - 1) >> 1
                    if heap_before(hf[p], hh[p], hn[p], fv, hv, v):
                        break
                    hf[i] = hf[p]
                    hh[i] = hh[p]
                    hn[i] = hn[p]
                    i = p
                hf[i] = fv
                hh[i] = hv
                hn[i] = v
            if any_new and not fallback:
                counters[_ROT] += group
                break
        if fallback:
            n_deferred = 0


@njit(cache=True)
def _chain_search(
    work,
    switching,
    er,
    ec,
    gr,
    gc,
    heur,
    policy,
    search_id,
    entered,
    g,
    parent,
    chain_cells,
    evals,
    counters,
    max_iter,
    exit_nearer,
):
    """The three-neighbour search as the paper's Figure 5 walks it: one chain of cells.

    At the chain's head the pose vector points at the goal; the cell along it and its two
    neighbours are costed (F = G + H) and the chain steps to the best of them. "Searched" cells
    are those the chain has stood on in this search: when all three candidates are obstacles or
    searched, the pose vector turns 90 degrees counter-clockwise (up to three times, which
    covers all eight directions). Dead end (all eight are): the chain backs off one cell and
    looks again from there, the dead cell now searched. This is a depth-first search that enters
    each cell at most once and leaves a cell only when all its neighbours are searched or
    blocked, so it explores the entry's whole component before it gives up: complete without
    any fallback.

    Returns the cell index where the search ended (goal or exit), -1 if none, -2 on the bound.
    """
    h, w = work.shape
    entry = er * w + ec
    d_entry = _euclid(er, ec, gr, gc)
    counters[_TN_SEARCHES] += 1
    g[entry] = 0.0
    parent[entry] = -1
    top = 0
    v = entry
    while True:
        # Stand on v.
        vr = v // w
        vc = v - vr * w
        entered[v] = search_id
        counters[_TN_EXPANSIONS] += 1
        if vr == gr and vc == gc:
            return v
        if v != entry and not switching[vr, vc] and (not exit_nearer or _euclid(vr, vc, gr, gc) < d_entry):
            return v
        chain_cells[top] = v
        top += 1
        # Look for the next cell from the chain's head, backing off while it is a dead end.
        v = -1
        while top > 0:
            u = chain_cells[top - 1]
            ur = u // w
            uc = u - ur * w
            k0 = direction_towards(ur, uc, gr, gc)
            best_f = np.inf
            best_h = np.inf
            for group in range(4):
                if counters[_ITER] >= max_iter:
                    return -2
                counters[_ITER] += 1
                if group > 0:
                    counters[_ROT] += 1
                counters[_PAPER] += 3
                for j in range(3):
                    k = (k0 + 2 * group + _CANDIDATE_OFFSETS[j]) % 8
                    nr = ur + DR[k]
                    nc = uc + DC[k]
                    if nr < 0 or nr >= h or nc < 0 or nc >= w or work[nr, nc] != 0:
                        continue
                    n = nr * w + nc
                    if entered[n] == search_id or not diagonal_allowed(work, ur, uc, k, policy):
                        continue
                    evals[nr, nc] += 1
                    gn = g[u] + step_cost(k)
                    hn = heuristic(heur, nr, nc, gr, gc)
                    # Ties go to the earlier candidate: along the pose vector, then left, right.
                    if heap_before(gn + hn, hn, 0, best_f, best_h, 0):
                        best_f = gn + hn
                        best_h = hn
                        v = n
                        g[n] = gn
                if v >= 0:
                    break
            if v >= 0:
                parent[v] = u
                break
            top -= 1
            if top > 0:
                counters[_BACKOFF] += 1
        if v < 0:
            return -1


@njit(cache=True)
def _line_seeds(work, original, cr, cc, gr, gc, supercover, seeds_r, seeds_c):
    """The obstacle cells ahead on the line from (cr, cc) to the goal (Algorithm I's Intersect list).

    With ``supercover`` every cell the segment passes through (the region processing skips the
    free and the already processed ones, which purifies the list to one seed per region);
    otherwise only the first blocked cell of the Bresenham line, if it is a real obstacle. Returns
    how many cells were written to ``seeds_r`` / ``seeds_c``.
    """
    if supercover:
        return _supercover_line(cr, cc, gr, gc, seeds_r, seeds_c)
    br, bc = _first_blocked_on_line(work, cr, cc, gr, gc)
    if br < 0 or original[br, bc] == 0:
        return 0
    seeds_r[0] = br
    seeds_c[0] = bc
    return 1


@njit(cache=True)
def tnapf_kernel(
    original,
    sr,
    sc,
    gr,
    gc,
    heur,
    policy,
    radius,
    margin,
    use_rectangles,
    use_field,
    chain,
    supercover,
    exit_nearer,
    cut_adjacent,
    max_iter,
):
    """Plan from (sr, sc) to (gr, gc) on a uint8 mask (non-zero = blocked).

    The robot walks by attraction (eq. 13-14) outside switching areas; on entering one (or when an
    attraction step is blocked) a three-neighbour search runs from there until it reaches a cell
    outside every switching area that is nearer the goal than the entry, or the goal itself.
    ``radius < 0`` grows whole obstacle regions; otherwise regions grow inside a window of that
    half-width. ``chain`` selects the Figure 5 chain over the open-list search.

    Returns:
        (status, path (L, 2), length in cells, evaluations per cell, cells expanded or stepped on,
         virtual obstacle mask, switching area mask, counters)
    """
    h, w = original.shape
    n = h * w
    if radius < 0:
        radius = h + w  # a window larger than the map: whole 8-connected regions
    work = original.copy()
    virtual = np.zeros((h, w), np.uint8)
    switching = np.zeros((h, w), np.bool_)
    processed = np.zeros((h, w), np.bool_)
    on_path = np.zeros((h, w), np.bool_)
    evals = np.zeros((h, w), np.int32)
    scratch_r = np.empty(n, np.int64)
    scratch_c = np.empty(n, np.int64)
    queue = np.empty(n, np.int64)
    heap_key = np.empty(n, np.float64)
    mark = np.zeros(n, np.int64)
    stamp = 0
    searched = np.zeros(n, np.int64)
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    if chain:
        chain_cells = np.empty(n, np.int64)  # each cell is entered at most once per search
        deferred = np.empty(0, np.int64)
        hf = np.empty(0, np.float64)
        hh = np.empty(0, np.float64)
        hn = np.empty(0, np.int64)
    else:
        chain_cells = np.empty(0, np.int64)
        deferred = np.empty(n, np.int64)
        # A cell is generated at most once per local search, so n heap slots suffice.
        hf = np.empty(n, np.float64)
        hh = np.empty(n, np.float64)
        hn = np.empty(n, np.int64)
    line_r = np.empty(2 * (h + w) + 4, np.int64)
    line_c = np.empty(2 * (h + w) + 4, np.int64)
    segment = np.empty(n, np.int64)
    counters = np.zeros(len(COUNTERS), np.int64)

    buf = np.empty((max(64, h + w), 2), np.int64)
    buf = _append(buf, 0, sr, sc)
    length = 1
    on_path[sr, sc] = True
    status = NO_PATH
    cr = sr
    cc = sc
    pending = False
    pending_r = 0
    pending_c = 0
    force_search = False
    while True:
        if cr == gr and cc == gc:
            status = FOUND
            break
        if counters[_ITER] >= max_iter:
            status = BOUND_HIT
            break

        m = _line_seeds(work, original, cr, cc, gr, gc, supercover, line_r, line_c)
        if pending:
            # an obstacle the last attraction step ran into, which the line missed
            line_r[m] = pending_r
            line_c[m] = pending_c
            m += 1
            pending = False
        for i in range(m):
            if original[line_r[i], line_c[i]] != 0 and not processed[line_r[i], line_c[i]]:
                stamp = _process_region(
                    original, work, processed, virtual, switching, on_path, line_r[i], line_c[i], cr, cc,
                    gr, gc, radius, margin, use_rectangles, policy, counters, scratch_r, scratch_c, queue,
                    mark, stamp, heap_key,
                )  # fmt: skip

        if use_field and not switching[cr, cc] and not force_search:
            # eq. 14: F_att = m1 * d * grad(d) = m1 * (X_goal - X); one cell along its direction.
            # m1 > 0 scales the force, not its direction, so on a grid of unit steps it drops out.
            k = int(round(math.atan2(float(gr - cr), float(gc - cc)) / (math.pi / 4.0))) % 8
            nr = cr + DR[k]
            nc = cc + DC[k]
            counters[_PAPER] += 1  # the one cell whose potential the step looks at
            if work[nr, nc] == 0 and diagonal_allowed(work, cr, cc, k, policy):
                counters[_ITER] += 1
                counters[_APF] += 1
                evals[nr, nc] += 1
                buf = _append(buf, length, nr, nc)
                length += 1
                on_path[nr, nc] = True
                cr = nr
                cc = nc
                continue
            counters[_APF_BLOCKED] += 1
            # The step's cell (or the corner it would cut) is an obstacle the line missed: it is
            # processed next time round, so that it gets a rectangle and a switching area of its
            # own, and the three-neighbour search then runs from this cell.
            pending_r, pending_c = nr, nc
            if original[nr, nc] == 0 and (k & 1):
                pending_r, pending_c = (nr, cc) if original[nr, cc] != 0 else (cr, nc)
            pending = True
            force_search = True
            continue
        force_search = False

        if chain:
            end = _chain_search(
                work,
                switching,
                cr,
                cc,
                gr,
                gc,
                heur,
                policy,
                counters[_TN_SEARCHES] + 1,
                searched,
                g,
                parent,
                chain_cells,
                evals,
                counters,
                max_iter,
                exit_nearer,
            )
        else:
            end = _three_neighbor_search(
                work,
                switching,
                cr,
                cc,
                gr,
                gc,
                heur,
                policy,
                counters[_TN_SEARCHES] + 1,
                searched,
                g,
                parent,
                deferred,
                hf,
                hh,
                hn,
                evals,
                counters,
                max_iter,
                exit_nearer,
            )
        if end == -2:
            status = BOUND_HIT
            break
        if end < 0:
            break
        m = 0
        v = end
        while parent[v] >= 0:
            segment[m] = v
            m += 1
            v = parent[v]
        for i in range(m - 1, -1, -1):
            r = segment[i] // w
            c = segment[i] - r * w
            buf = _append(buf, length, r, c)
            length += 1
            on_path[r, c] = True
        cr = end // w
        cc = end - cr * w

    if status != FOUND:
        return (status, np.empty((0, 2), np.int64), np.inf, evals, 0, virtual, switching, counters)
    path, loops = _remove_loops(buf, length, n, w)
    counters[_LOOPS] = loops
    if cut_adjacent:
        path, cuts = _cut_adjacent_loops(path, work, policy, n, w)
        counters[_LOOPS] += cuts
    total = 0.0
    for i in range(1, path.shape[0]):
        diag = path[i, 0] != path[i - 1, 0] and path[i, 1] != path[i - 1, 1]
        total += step_cost(1 if diag else 0)
    expanded = counters[_APF] + counters[_TN_EXPANSIONS]
    return status, path, total, evals, expanded, virtual, switching, counters

"""Compiled TNAPF, part two: the three-neighbour search (Figures 5 and 8), as the paper's chain or
over an A* open list. docs/algorithm.md gives the rules."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.planning._kernel_codes import (
    CORNER_ALLOW,
    CORNER_FORBID,
    CTR_CHAIN_BACKOFFS,
    CTR_FULL_EXPANSION_FALLBACKS,
    CTR_ITERATIONS,
    CTR_NODES_PAPER,
    CTR_ROTATIONS,
    CTR_THREE_NEIGHBOR_EXPANSIONS,
    CTR_THREE_NEIGHBOR_SEARCHES,
    SEARCH_BOUND_HIT,
    SEARCH_DEAD_END,
)
from tnapf_sim.planning._kernels_common import (
    DC,
    DR,
    SQRT2,
    diagonal_allowed,
    direction_towards,
    heap_before,
    heuristic,
    step_cost,
)

# Three-neighbour candidates relative to the pose direction: along it first, then left, then
# right, so equal F values are broken the same way on every run.
_CANDIDATE_OFFSETS = np.array([0, 1, 7], dtype=np.int64)


@njit(cache=True)
def _euclid(r, c, gr, gc):
    return math.sqrt(float((r - gr) * (r - gr) + (c - gc) * (c - gc)))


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

    Returns the cell index where the search ended (goal or exit), SEARCH_DEAD_END if none,
    SEARCH_BOUND_HIT on the bound.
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
    counters[CTR_THREE_NEIGHBOR_SEARCHES] += 1
    u = entry
    k0 = 0
    while True:
        # Either one cell taken from the open list, to be expanded by up to four groups of three
        # candidates, or (the fallback) every cell expanded so far, one group of eight each.
        fallback = size == 0 and not has_c
        if fallback:
            if n_deferred == 0:
                return SEARCH_DEAD_END
            counters[CTR_FULL_EXPANSION_FALLBACKS] += 1
            n_groups = n_deferred
            group_size = 8
        else:
            if counters[CTR_ITERATIONS] >= max_iter:
                return SEARCH_BOUND_HIT
            counters[CTR_ITERATIONS] += 1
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
            counters[CTR_THREE_NEIGHBOR_EXPANSIONS] += 1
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
            counters[CTR_NODES_PAPER] += group_size  # the paper counts every cell of a group it looks at
            for j in range(group_size):
                k = j if fallback else (k0 + 2 * group + _CANDIDATE_OFFSETS[j]) % 8
                vr = ur + DR[k]
                vc = uc + DC[k]
                if vr < 0 or vr >= h or vc < 0 or vc >= w or work[vr, vc] != 0:
                    continue
                v = vr * w + vc
                if searched[v] == search_id:
                    continue
                if (k & 1) and policy != CORNER_ALLOW:
                    # The corner-cutting policy (see diagonal_allowed), written out as in A*.
                    a = work[vr, uc] != 0
                    b = work[ur, vc] != 0
                    if (a or b) if policy == CORNER_FORBID else (a and b):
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
                counters[CTR_ROTATIONS] += group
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

    Returns the cell index where the search ended (goal or exit), SEARCH_DEAD_END if none,
    SEARCH_BOUND_HIT on the bound.
    """
    h, w = work.shape
    entry = er * w + ec
    d_entry = _euclid(er, ec, gr, gc)
    counters[CTR_THREE_NEIGHBOR_SEARCHES] += 1
    g[entry] = 0.0
    parent[entry] = -1
    top = 0
    v = entry
    while True:
        # Stand on v.
        vr = v // w
        vc = v - vr * w
        entered[v] = search_id
        counters[CTR_THREE_NEIGHBOR_EXPANSIONS] += 1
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
                if counters[CTR_ITERATIONS] >= max_iter:
                    return SEARCH_BOUND_HIT
                counters[CTR_ITERATIONS] += 1
                if group > 0:
                    counters[CTR_ROTATIONS] += 1
                counters[CTR_NODES_PAPER] += 3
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
                counters[CTR_CHAIN_BACKOFFS] += 1
        if v < 0:
            return SEARCH_DEAD_END

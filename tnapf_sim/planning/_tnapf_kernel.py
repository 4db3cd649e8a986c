"""Compiled TNAPF, the walk: attraction steps in free space, the three-neighbour search near
processed obstacles (``_tnapf_search``), obstacle processing ahead (``_tnapf_regions``), and the
loops cut from the finished path.

docs/algorithm.md states every rule next to the paper's equation numbers; the comments here only
say why a line is the way it is.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.planning._kernel_codes import (
    CORNER_ALLOW,
    CTR_ATTRACTION_BLOCKED,
    CTR_ITERATIONS,
    CTR_LOOPS_REMOVED,
    CTR_NODES_PAPER,
    CTR_POTENTIAL_FIELD_STEPS,
    CTR_THREE_NEIGHBOR_EXPANSIONS,
    CTR_THREE_NEIGHBOR_SEARCHES,
    N_COUNTERS,
    SEARCH_BOUND_HIT,
    WHOLE_REGIONS,
)
from tnapf_sim.planning._kernels_common import (
    BOUND_HIT,
    DC,
    DR,
    FOUND,
    NO_PATH,
    diagonal_allowed,
    step_cost,
)
from tnapf_sim.planning._tnapf_regions import _carry_witness, _goal_reachable, _line_seeds, _process_region
from tnapf_sim.planning._tnapf_search import _chain_search, _three_neighbor_search


@njit(cache=True)
def work_bytes(h, w, chain):
    """The scratch :func:`tnapf_kernel` carves from its ``scratch`` buffer on an ``h`` x ``w`` map:
    eight 8-byte arrays of a cell each, one more for the chain search or four for the open list,
    three 4-byte ones and three of a byte."""
    return ((72 if chain else 96) + 15) * h * w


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
def _remove_loops(buf, length, pos, seen, tag, width):
    """Cut every loop from a cell path (a later visit of a cell drops the cells in between).

    ``pos[v]`` is the cell's place in the path so far where ``seen[v] == tag`` (``tag`` > 0, a
    value ``seen`` holds nowhere yet): two arrays the walk is done with, so that no array of the
    map's size is filled for this (on a 2048 x 2048 map, each such fill took longer than many
    whole searches)."""
    out = np.empty((length, 2), np.int64)
    m = 0
    loops = 0
    for i in range(length):
        v = buf[i, 0] * width + buf[i, 1]
        if seen[v] == tag:
            for j in range(pos[v] + 1, m):
                seen[out[j, 0] * width + out[j, 1]] = 0
            m = pos[v] + 1
            loops += 1
        else:
            out[m, 0] = buf[i, 0]
            out[m, 1] = buf[i, 1]
            pos[v] = m
            seen[v] = tag
            m += 1
    return out[:m].copy(), loops


@njit(cache=True)
def _cut_adjacent_loops(path, work, policy, pos, seen, tag, width):
    """Cut every loop that brings the path back next to a cell it has passed.

    From each kept cell the path goes straight to the last later cell that is a legal 8-neighbour
    of it, dropping the cells in between. The path has no repeated cell (see _remove_loops), so
    each cell's position is unique: ``pos[v]`` where ``seen[v] == tag``, as in _remove_loops.
    Returns the new path and how many loops were cut.
    """
    length = path.shape[0]
    for i in range(length):
        v = path[i, 0] * width + path[i, 1]
        pos[v] = i
        seen[v] = tag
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
            v = nr * width + nc
            if seen[v] != tag:
                continue
            j = pos[v]
            if j > best and diagonal_allowed(work, r, c, k, policy):
                best = j
        if best > i + 1:
            cuts += 1
        i = best
    return out[:m].copy(), cuts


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
    scratch,
):
    """Plan from (sr, sc) to (gr, gc) on a uint8 mask (non-zero = blocked).

    The robot walks by attraction (eq. 13-14) outside switching areas; on entering one (or when an
    attraction step is blocked) a three-neighbour search runs from there until it reaches a cell
    outside every switching area that is nearer the goal than the entry, or the goal itself.
    ``radius`` WHOLE_REGIONS grows whole obstacle regions; otherwise regions grow inside a window of that
    half-width. ``chain`` selects the Figure 5 chain over the open-list search. ``scratch`` is a
    uint8 buffer of at least :func:`work_bytes` bytes, whatever it holds.

    Returns:
        (status, path (L, 2), length in cells, evaluations per cell, cells expanded or stepped on,
         virtual obstacle mask, switching area mask (its free cells), counters)
    """
    h, w = original.shape
    n = h * w
    if radius == WHOLE_REGIONS:
        radius = h + w  # a window larger than the map: whole 8-connected regions
    virtual = np.zeros((h, w), np.bool_)
    switching = np.zeros((h, w), np.bool_)
    evals = np.zeros((h, w), np.int32)
    # N_COUNTERS is frozen into the compiled (and cached) kernel; the cache is keyed on the content
    # of every kernel file (see cache_keys), so an edit of _kernel_codes.py recompiles this too
    counters = np.zeros(N_COUNTERS, np.int64)
    # The scratch, from the kept buffer (see work_bytes): the 8-byte arrays first, so every view is
    # aligned to its item. On a 1024 x 1024 map at 10 % a plan took 15.5 ms when these were
    # allocated on every call and 7.8 ms when the allocator kept its pages.
    if scratch.size < work_bytes(h, w, chain):
        raise ValueError("TNAPF work buffer smaller than work_bytes()")
    o = 0
    link = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    # Virtual obstacles never change whether a path exists (docs/algorithm.md), so the answer on
    # the original grid is the walk's answer; it is only ever cheaper to know it first.
    if not _goal_reachable(original, sr, sc, gr, gc, policy == CORNER_ALLOW, link):
        return (NO_PATH, np.empty((0, 2), np.int64), np.inf, evals, 0, virtual, switching, counters)
    scratch_r = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    scratch_c = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    queue = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    par = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    g = scratch[o : o + 8 * n].view(np.float64)
    o += 8 * n
    parent = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    segment = scratch[o : o + 8 * n].view(np.int64)
    o += 8 * n
    if chain:
        chain_cells = scratch[o : o + 8 * n].view(np.int64)  # each cell is entered once per search
        o += 8 * n
        deferred = np.empty(0, np.int64)
        hf = np.empty(0, np.float64)
        hh = np.empty(0, np.float64)
        hn = np.empty(0, np.int64)
    else:
        chain_cells = np.empty(0, np.int64)
        deferred = scratch[o : o + 8 * n].view(np.int64)
        o += 8 * n
        # A cell is generated at most once per local search, so n heap slots suffice.
        hf = scratch[o : o + 8 * n].view(np.float64)
        o += 8 * n
        hh = scratch[o : o + 8 * n].view(np.float64)
        o += 8 * n
        hn = scratch[o : o + 8 * n].view(np.int64)
        o += 8 * n
    # Stamps (of searches, floods, witnesses) in 32 bits: these are zeroed on every call, and on
    # large maps the bytes zeroed are a good part of the time of a whole plan.
    wit = scratch[o : o + 4 * n].view(np.int32)
    o += 4 * n
    mark = scratch[o : o + 4 * n].view(np.int32)
    o += 4 * n
    searched = scratch[o : o + 4 * n].view(np.int32)
    o += 4 * n
    wit[:] = 0
    mark[:] = 0
    searched[:] = 0
    witness = np.zeros(4, np.int64)
    stamp = 0
    work = scratch[o : o + n].reshape(h, w)
    o += n
    work[:] = original
    processed = scratch[o : o + n].view(np.bool_).reshape(h, w)
    o += n
    on_path = scratch[o : o + n].view(np.bool_).reshape(h, w)
    o += n
    processed[:] = False
    on_path[:] = False
    line_r = np.empty(2 * (h + w) + 4, np.int64)
    line_c = np.empty(2 * (h + w) + 4, np.int64)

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
        if counters[CTR_ITERATIONS] >= max_iter:
            status = BOUND_HIT
            break

        _carry_witness(work, wit, witness, buf, length, policy == CORNER_ALLOW)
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
                    mark, stamp, link, par, wit, witness,
                )  # fmt: skip
        if witness[0] > 0 and witness[3] == 0:
            witness[3] = length  # a witness found from this cell, the walk's last

        if use_field and not switching[cr, cc] and not force_search:
            # eq. 14: F_att = m1 * d * grad(d) = m1 * (X_goal - X); one cell along its direction.
            # m1 > 0 scales the force, not its direction, so on a grid of unit steps it drops out.
            k = int(round(math.atan2(float(gr - cr), float(gc - cc)) / (math.pi / 4.0))) % 8
            nr = cr + DR[k]
            nc = cc + DC[k]
            counters[CTR_NODES_PAPER] += 1  # the one cell whose potential the step looks at
            if work[nr, nc] == 0 and diagonal_allowed(work, cr, cc, k, policy):
                counters[CTR_ITERATIONS] += 1
                counters[CTR_POTENTIAL_FIELD_STEPS] += 1
                evals[nr, nc] += 1
                buf = _append(buf, length, nr, nc)
                length += 1
                on_path[nr, nc] = True
                cr = nr
                cc = nc
                continue
            counters[CTR_ATTRACTION_BLOCKED] += 1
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
                counters[CTR_THREE_NEIGHBOR_SEARCHES] + 1,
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
                counters[CTR_THREE_NEIGHBOR_SEARCHES] + 1,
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
        if end == SEARCH_BOUND_HIT:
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

    # The switching area as reported: its free cells only (a pass here, not three map-sized
    # temporaries in the wrapper).
    for r in range(h):
        for c in range(w):
            # without a branch: on a random map the processor mispredicts many of them
            switching[r, c] &= work[r, c] == 0
    if status != FOUND:
        return (status, np.empty((0, 2), np.int64), np.inf, evals, 0, virtual, switching, counters)
    # link and mark are free now: the loop cuts keep each cell's place in the path there
    path, loops = _remove_loops(buf, length, link, mark, stamp + 1, w)
    counters[CTR_LOOPS_REMOVED] = loops
    if cut_adjacent:
        path, cuts = _cut_adjacent_loops(path, work, policy, link, mark, stamp + 2, w)
        counters[CTR_LOOPS_REMOVED] += cuts
    total = 0.0
    for i in range(1, path.shape[0]):
        diag = path[i, 0] != path[i - 1, 0] and path[i, 1] != path[i - 1, 1]
        total += step_cost(1 if diag else 0)
    expanded = counters[CTR_POTENTIAL_FIELD_STEPS] + counters[CTR_THREE_NEIGHBOR_EXPANSIONS]
    return status, path, total, evals, expanded, virtual, switching, counters

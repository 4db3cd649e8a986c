"""Compiled jump point search (Harabor and Grastien, 2011) on the 8-neighbour grid, optimal under each
corner rule: 'allow' (the original paper's moves), 'allow_one' and 'forbid' (no corner cutting, the
Moving AI rule), each with its own forced-neighbour and pruning rules.

Directions are (dr, dc) with rows as y. A straight jump stops at a cell with a forced neighbour;
a diagonal jump stops where a straight jump from it would stop. The pruned neighbours of a jump
point are the natural ones of its arrival direction plus its forced ones, and every move taken is
checked against the corner rule, so pruning can only ever drop moves, never add an illegal one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tnapf_sim.planning._kernel_codes import CORNER_ALLOW_ONE, CORNER_FORBID, NO_CELL
from tnapf_sim.planning._kernels_common import BOUND_HIT, DC, DR, FOUND, NO_PATH, heap_before, parent_chain

# Cells on the framed flat grid (see _frame_into): a frame of blocked cells round the map, so that no
# neighbour needs a bounds test, and one index per cell, so that a step is one add. Every jump loop
# below is written out with no call per cell: a call that takes arrays pays atomic reference-count
# updates on each, which made the first version (a call per scanned cell) slower than A*.
_UNSEEN = 0
_OPEN = 1
_CLOSED = 2


@njit(cache=True)
def _frame_into(blocked, free):
    """``free`` (the framed flat grid, whatever it held) set to 1 on the map's free cells and 0 on
    its blocked cells and the frame."""
    h, w = blocked.shape
    fw = w + 2
    free[: fw + 1] = 0
    for r in range(h):
        row = (r + 1) * fw + 1
        for c in range(w):
            # without a branch, as in the A* kernel: on a random map the processor mispredicts many
            free[row + c] = blocked[r, c] == 0
        free[row + w] = 0  # this row's right frame cell and the next row's left one
        free[row + w + 1] = 0
    free[free.size - fw :] = 0


@njit(cache=True)
def work_bytes(h, w):
    """The scratch :func:`jps_kernel` carves from its ``work`` buffer on an ``h`` x ``w`` map."""
    return 22 * (h + 2) * (w + 2)


@njit(cache=True)
def _scan(free, u, o, s, goal, cut, scanned):
    """The straight jump from ``u`` by offset ``o`` (``s``: the offset across it): the next jump
    point, or NO_CELL. A jump point is the goal or a cell with a forced neighbour: without corner
    cutting (``cut`` 0), where a wall beside the run ends; with it, where a wall beside the run
    leaves a diagonal past its end."""
    while True:
        v = u + o
        if free[v] == 0:
            return NO_CELL
        u = v
        scanned[u] += 1
        if u == goal:
            return u
        if cut == 0:
            if (free[u + s] != 0 and free[u + s - o] == 0) or (free[u - s] != 0 and free[u - s - o] == 0):
                return u
        elif (free[u + s + o] != 0 and free[u + s] == 0) or (free[u - s + o] != 0 and free[u - s] == 0):
            return u


@njit(cache=True)
def _jump(free, u, dr, dc, fw, goal, policy, scanned):
    """From ``u`` in direction (dr, dc): the next jump point, or NO_CELL. A diagonal run stops where a
    straight run from it would stop (or, with corner cutting, at a forced neighbour)."""
    cut = 0 if policy == CORNER_FORBID else 1
    if dr == 0:
        return _scan(free, u, dc, fw, goal, cut, scanned)
    if dc == 0:
        return _scan(free, u, dr * fw, 1, goal, cut, scanned)
    oh = dc
    ov = dr * fw
    o = oh + ov
    while True:
        if free[u + o] == 0:
            return NO_CELL
        if policy == CORNER_FORBID and (free[u + ov] == 0 or free[u + oh] == 0):
            return NO_CELL
        if policy == CORNER_ALLOW_ONE and free[u + ov] == 0 and free[u + oh] == 0:
            return NO_CELL
        u += o
        scanned[u] += 1
        if u == goal:
            return u
        if policy != CORNER_FORBID and (
            (free[u + ov - oh] != 0 and free[u - oh] == 0) or (free[u - ov + oh] != 0 and free[u - ov] == 0)
        ):
            return u
        if _scan(free, u, ov, 1, goal, cut, scanned) >= 0:
            return u
        if _scan(free, u, oh, fw, goal, cut, scanned) >= 0:
            return u


@njit(cache=True, inline="always")
def _sign(v):
    return (v > 0) - (v < 0)


@njit(cache=True)
def _successor_directions(free, u, dr, dc, fw, policy, out):
    """The pruned directions (indices 0-7) to search from ``u``, reached moving (dr, dc); all
    eight from the start (dr = dc = 0). Returns how many were written to ``out``."""
    n = 0
    if dr == 0 and dc == 0:
        for k in range(8):
            out[n] = k
            n += 1
        return n
    for k in range(8):
        kr, kc = DR[k], DC[k]
        keep = False
        if dr != 0 and dc != 0:
            # natural: the two straight parts and the diagonal itself
            keep = (kr == dr and kc == 0) or (kr == 0 and kc == dc) or (kr == dr and kc == dc)
            if policy != CORNER_FORBID:  # forced, where a corner could be cut round a wall behind
                keep = keep or (kr == dr and kc == -dc and free[u - dc] == 0)
                keep = keep or (kr == -dr and kc == dc and free[u - dr * fw] == 0)
        elif dc != 0:  # moving along a row
            keep = kr == 0 and kc == dc
            if policy == CORNER_FORBID:
                # without corner cutting a cell beside is reached as cheaply through here as by a
                # diagonal from behind only when that diagonal is legal; keep both turns and both
                # forward diagonals (the legal ones are taken), which keeps every optimal path
                keep = keep or (kr != 0 and (kc == 0 or kc == dc))
            else:
                for side in (-1, 1):
                    if free[u + side * fw] == 0:
                        keep = keep or (kr == side and kc == dc)
        else:  # moving along a column
            keep = kr == dr and kc == 0
            if policy == CORNER_FORBID:
                keep = keep or (kc != 0 and (kr == 0 or kr == dr))
            else:
                for side in (-1, 1):
                    if free[u + side] == 0:
                        keep = keep or (kc == side and kr == dr)
        if keep:
            out[n] = k
            n += 1
    return n


@njit(cache=True, inline="always")
def _octile(a, b):
    lo = min(a, b)
    return float(max(a, b) - lo) + math.sqrt(2.0) * lo


@njit(cache=True)
def jps_kernel(blocked, sr, sc, gr, gc, policy, max_expansions, work):
    """Jump point search from (sr, sc) to (gr, gc), octile H; the open list orders as every
    search's (lower F, then lower H, then lower cell index). ``work``: a uint8 buffer of at least
    :func:`work_bytes` bytes, whatever it holds (kept between calls: see planning/_workspace.py).

    Returns (status, cell path (N, 2) int64 from start to goal with every cell between jump points,
    length in cells, per-cell scan counts, jump points expanded, jump points generated).
    """
    h, w = blocked.shape
    fw = w + 2
    n = (h + 2) * fw
    inv_fw = 1.0 / fw
    if work.size < work_bytes(h, w):
        raise ValueError("JPS work buffer smaller than work_bytes()")
    g = work[: 8 * n].view(np.float64)
    parent = work[8 * n : 16 * n].view(np.int64)
    scanned = work[16 * n : 20 * n].view(np.int32)
    state = work[20 * n : 21 * n]
    free = work[21 * n : 22 * n]
    scanned[:] = 0
    state[:] = _UNSEEN
    _frame_into(blocked, free)
    cap = 1024
    hf = np.empty(cap)
    hh = np.empty(cap)
    hn = np.empty(cap, np.int64)
    dirs = np.empty(8, np.int64)
    start = (sr + 1) * fw + sc + 1
    goal = (gr + 1) * fw + gc + 1
    g[start] = 0.0
    parent[start] = start
    state[start] = _OPEN
    h0 = _octile(abs(sr - gr), abs(sc - gc))
    hf[0] = h0
    hh[0] = h0
    hn[0] = start
    size = 1
    expanded = 0
    generated = 0
    status = NO_PATH
    # The heap's sift loops are written out, as in the A* kernel. Entries are not decreased in
    # place: an improved cell is pushed again and its stale entries are skipped when popped.
    while size > 0:
        u = hn[0]
        size -= 1
        xf, xh, xn = hf[size], hh[size], hn[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            right = child + 1
            if right < size and heap_before(hf[right], hh[right], hn[right], hf[child], hh[child], hn[child]):
                child = right
            if not heap_before(hf[child], hh[child], hn[child], xf, xh, xn):
                break
            hf[i], hh[i], hn[i] = hf[child], hh[child], hn[child]
            i = child
        if size > 0:
            hf[i], hh[i], hn[i] = xf, xh, xn
        if state[u] == _CLOSED:
            continue
        state[u] = _CLOSED
        expanded += 1
        if u == goal:
            status = FOUND
            break
        if expanded >= max_expansions:
            status = BOUND_HIT
            break
        ur = int((u + 0.5) * inv_fw)
        uc = u - ur * fw
        p = parent[u]
        pr = int((p + 0.5) * inv_fw)
        pc = p - pr * fw
        count = _successor_directions(free, u, _sign(ur - pr), _sign(uc - pc), fw, policy, dirs)
        gu = g[u]
        for d in range(count):
            k = dirs[d]
            v = _jump(free, u, DR[k], DC[k], fw, goal, policy, scanned)
            if v < 0 or state[v] == _CLOSED:
                continue
            vr = int((v + 0.5) * inv_fw)
            vc = v - vr * fw
            cand = gu + _octile(abs(vr - ur), abs(vc - uc))
            generated += 1
            if state[v] == _OPEN and cand >= g[v]:
                continue
            g[v] = cand
            parent[v] = u
            state[v] = _OPEN
            hv = _octile(abs(vr - gr - 1), abs(vc - gc - 1))
            fv = cand + hv
            if size == cap:
                cap *= 2
                nf = np.empty(cap)
                nh = np.empty(cap)
                nn = np.empty(cap, np.int64)
                nf[:size] = hf[:size]
                nh[:size] = hh[:size]
                nn[:size] = hn[:size]
                hf, hh, hn = nf, nh, nn
            i = size
            size += 1
            while i > 0:
                q = (i - 1) >> 1
                if heap_before(hf[q], hh[q], hn[q], fv, hv, v):
                    break
                hf[i], hh[i], hn[i] = hf[q], hh[q], hn[q]
                i = q
            hf[i], hh[i], hn[i] = fv, hv, v
    counts = scanned.reshape(h + 2, fw)[1:-1, 1:-1].copy()
    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, counts, expanded, generated
    return status, _fill_runs(parent_chain(parent, start, goal, fw, 1)), g[goal], counts, expanded, generated


@njit(cache=True)
def _fill_runs(points):
    """Every cell of a path given by its jump points (consecutive points lie on one straight or
    diagonal run)."""
    cells = 1
    for i in range(1, len(points)):
        cells += max(abs(points[i, 0] - points[i - 1, 0]), abs(points[i, 1] - points[i - 1, 1]))
    path = np.empty((cells, 2), np.int64)
    path[0] = points[0]
    k = 0
    for i in range(1, len(points)):
        r, c = points[i - 1, 0], points[i - 1, 1]
        sr, sc = _sign(points[i, 0] - r), _sign(points[i, 1] - c)
        while r != points[i, 0] or c != points[i, 1]:
            r += sr
            c += sc
            k += 1
            path[k, 0], path[k, 1] = r, c
    return path

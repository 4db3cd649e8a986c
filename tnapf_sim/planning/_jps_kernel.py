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

from tnapf_sim.planning._anyangle_kernel import _pop, _push, parent_chain
from tnapf_sim.planning._kernels_common import BOUND_HIT, DC, DR, FOUND, NO_PATH


@njit(cache=True, inline="always")
def _free(blocked, r, c):
    return 0 <= r < blocked.shape[0] and 0 <= c < blocked.shape[1] and blocked[r, c] == 0


@njit(cache=True)
def _can_move(blocked, r, c, dr, dc, policy):
    """Whether the single move from (r, c) by (dr, dc) is legal."""
    if not _free(blocked, r + dr, c + dc):
        return False
    if dr == 0 or dc == 0 or policy == 2:
        return True
    a = _free(blocked, r + dr, c)
    b = _free(blocked, r, c + dc)
    return (a and b) if policy == 0 else (a or b)


@njit(cache=True)
def _forced(blocked, r, c, dr, dc, policy):
    """Whether (r, c), reached moving by (dr, dc), has a forced neighbour under the rule."""
    if policy == 0:
        # no corner cutting: a straight move has a forced neighbour where a wall beside it ends;
        # a diagonal move never has one (both cells beside it are free, so no shortcut is hidden)
        if dr == 0:
            return (_free(blocked, r + 1, c) and not _free(blocked, r + 1, c - dc)) or (
                _free(blocked, r - 1, c) and not _free(blocked, r - 1, c - dc)
            )
        if dc == 0:
            return (_free(blocked, r, c + 1) and not _free(blocked, r - dr, c + 1)) or (
                _free(blocked, r, c - 1) and not _free(blocked, r - dr, c - 1)
            )
        return False
    # corner cutting (allowed always, or with one free cell beside): the original rules
    if dr == 0:
        return (_free(blocked, r + 1, c + dc) and not _free(blocked, r + 1, c)) or (
            _free(blocked, r - 1, c + dc) and not _free(blocked, r - 1, c)
        )
    if dc == 0:
        return (_free(blocked, r + dr, c + 1) and not _free(blocked, r, c + 1)) or (
            _free(blocked, r + dr, c - 1) and not _free(blocked, r, c - 1)
        )
    return (_free(blocked, r + dr, c - dc) and not _free(blocked, r, c - dc)) or (
        _free(blocked, r - dr, c + dc) and not _free(blocked, r - dr, c)
    )


@njit(cache=True)
def _jump_straight(blocked, r, c, dr, dc, gr, gc, policy, scanned):
    """From (r, c) along a straight direction: the next jump point, or (-1, -1)."""
    while True:
        if not _can_move(blocked, r, c, dr, dc, policy):
            return -1, -1
        r += dr
        c += dc
        scanned[r, c] += 1
        if (r == gr and c == gc) or _forced(blocked, r, c, dr, dc, policy):
            return r, c


@njit(cache=True)
def _jump(blocked, r, c, dr, dc, gr, gc, policy, scanned):
    """From (r, c) in direction (dr, dc): the next jump point, or (-1, -1)."""
    if dr == 0 or dc == 0:
        return _jump_straight(blocked, r, c, dr, dc, gr, gc, policy, scanned)
    while True:
        if not _can_move(blocked, r, c, dr, dc, policy):
            return -1, -1
        r += dr
        c += dc
        scanned[r, c] += 1
        if (r == gr and c == gc) or _forced(blocked, r, c, dr, dc, policy):
            return r, c
        if _jump_straight(blocked, r, c, dr, 0, gr, gc, policy, scanned)[0] >= 0:
            return r, c
        if _jump_straight(blocked, r, c, 0, dc, gr, gc, policy, scanned)[0] >= 0:
            return r, c


@njit(cache=True, inline="always")
def _sign(v):
    return (v > 0) - (v < 0)


@njit(cache=True)
def _successor_directions(blocked, r, c, pr, pc, policy, out):
    """The pruned directions (indices 0-7) to search from (r, c), reached from (pr, pc); all
    eight from the start. Returns how many were written to ``out``."""
    n = 0
    if pr < 0:
        for k in range(8):
            out[n] = k
            n += 1
        return n
    dr = _sign(r - pr)
    dc = _sign(c - pc)
    for k in range(8):
        kr, kc = DR[k], DC[k]
        keep = False
        if dr != 0 and dc != 0:
            # natural: the two straight parts and the diagonal itself
            keep = (kr == dr and kc == 0) or (kr == 0 and kc == dc) or (kr == dr and kc == dc)
            if policy != 0:  # forced, where a corner could be cut round a wall behind
                keep = keep or (kr == dr and kc == -dc and not _free(blocked, r, c - dc))
                keep = keep or (kr == -dr and kc == dc and not _free(blocked, r - dr, c))
        elif dc != 0:  # moving along a row
            keep = kr == 0 and kc == dc
            if policy == 0:
                # without corner cutting a cell beside is reached as cheaply through here as by a
                # diagonal from behind only when that diagonal is legal; keep both turns and both
                # forward diagonals (the legal ones are taken), which keeps every optimal path
                keep = keep or (kr != 0 and (kc == 0 or kc == dc))
            else:
                for side in (-1, 1):
                    if not _free(blocked, r + side, c):
                        keep = keep or (kr == side and kc == dc)
        else:  # moving along a column
            keep = kr == dr and kc == 0
            if policy == 0:
                keep = keep or (kc != 0 and (kr == 0 or kr == dr))
            else:
                for side in (-1, 1):
                    if not _free(blocked, r, c + side):
                        keep = keep or (kc == side and kr == dr)
        if keep:
            out[n] = k
            n += 1
    return n


@njit(cache=True, inline="always")
def _octile(r0, c0, r1, c1):
    a = abs(r0 - r1)
    b = abs(c0 - c1)
    lo = min(a, b)
    return float(max(a, b) - lo) + math.sqrt(2.0) * lo


@njit(cache=True)
def jps_kernel(blocked, sr, sc, gr, gc, policy, max_expansions):
    """Jump point search from (sr, sc) to (gr, gc), octile H.

    Returns (status, cell path (N, 2) int64 from start to goal with every cell between jump points,
    length in cells, per-cell scan counts, jump points expanded, jump points generated).
    """
    h, w = blocked.shape
    n = h * w
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    scanned = np.zeros((h, w), np.int32)
    heap_f = np.empty(1024, np.float64)
    heap_n = np.empty(1024, np.int64)
    dirs = np.empty(8, np.int64)
    start = sr * w + sc
    goal = gr * w + gc
    g[start] = 0.0
    heap_f, heap_n, size = _push(heap_f, heap_n, 0, _octile(sr, sc, gr, gc), start)
    expanded = 0
    generated = 0
    status = NO_PATH
    while size > 0:
        u, size = _pop(heap_f, heap_n, size)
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
        ur, uc = u // w, u % w
        p = parent[u]
        pr, pc = (p // w, p % w) if p >= 0 else (-1, -1)
        count = _successor_directions(blocked, ur, uc, pr, pc, policy, dirs)
        for i in range(count):
            k = dirs[i]
            jr, jc = _jump(blocked, ur, uc, DR[k], DC[k], gr, gc, policy, scanned)
            if jr < 0:
                continue
            v = jr * w + jc
            if closed[v]:
                continue
            cand = g[u] + _octile(ur, uc, jr, jc)
            generated += 1
            if cand < g[v]:
                g[v] = cand
                parent[v] = u
                heap_f, heap_n, size = _push(heap_f, heap_n, size, cand + _octile(jr, jc, gr, gc), v)
    if status != FOUND:
        return status, np.empty((0, 2), np.int64), np.inf, scanned, expanded, generated
    return status, _fill_runs(parent_chain(parent, start, goal, w)), g[goal], scanned, expanded, generated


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

"""Compiled steepest descent of the classic potential field (see ``apf``)."""

from __future__ import annotations

import numpy as np
from numba import njit

from tnapf_sim.planning._kernel_codes import NO_CELL
from tnapf_sim.planning._kernels_common import DC, DR, diagonal_allowed


@njit(cache=True)
def descend(potential, blocked, sr, sc, gr, gc, policy):
    """Steepest descent from (sr, sc); returns the cells walked and per-cell evaluation counts."""
    h, w = blocked.shape
    evals = np.zeros((h, w), np.int32)
    path = np.empty((h * w, 2), np.int64)
    path[0, 0], path[0, 1] = sr, sc
    n = 1
    r, c = sr, sc
    for _ in range(h * w):  # the potential falls at every step: at most every cell once
        if r == gr and c == gc:
            break
        best = potential[r, c]
        br = NO_CELL
        bc = NO_CELL
        for k in range(8):
            vr = r + DR[k]
            vc = c + DC[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or blocked[vr, vc]:
                continue
            if not diagonal_allowed(blocked, r, c, k, policy):
                continue
            evals[vr, vc] += 1
            if potential[vr, vc] < best:
                best = potential[vr, vc]
                br, bc = vr, vc
        if br < 0:
            break
        r, c = br, bc
        path[n, 0], path[n, 1] = r, c
        n += 1
    return path[:n].copy(), evals

"""Compiled inner loops of gmapping-lite's maps: beam integration into dense and tiled maps (the
scan matcher is in :mod:`tnapf_sim.slam._match`).

Maps are float32 log-odds arrays ``[row, col]`` with row 0 at the bottom, origin (x0, y0) of the
lower-left corner, square cells of ``res`` metres, as everywhere in the project.

The particles' maps are tiled (gmapping's HierarchicalArray2D patches): a particle's map is a
table ``[tile_row, tile_col]`` of indices into a pool of ``TILE x TILE`` tiles shared by every
particle (``pool[k, row * TILE + col]``; the hit pool holds 3 values a cell), -1 for a tile never
written (every cell 0, the prior). Tiles are shared along the
resampling ancestry and copied on write (:func:`integrate_tiled`); the hit offsets have a table and
pool of their own, since only the cells a beam ends in need them. A cell reads and is written
with the same float32 arithmetic, in the same order, as a dense map's, so the filter's results
do not depend on the tiling.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True)
def integrate_scan(
    logodds, hits, x0, y0, res, px, py, pyaw, ranges, angles, kinds, l_occ, l_free, l_min, l_max
):
    """Add one scan to a log-odds map with the inverse sensor model, by exact cell traversal.

    ``kinds[i]``: 1 = a hit at ``ranges[i]`` (cells before it free, its cell occupied),
    2 = no hit (cells up to ``ranges[i]`` free, nothing occupied), 0 = skip the beam.
    Each cell is updated once per beam (Amanatides-Woo traversal), clamped to [l_min, l_max].
    ``hits[r, c]`` accumulates (sum of x offsets, sum of y offsets, count) of the hit points from
    the cell centre, so the scan matcher can use where in a cell the surface really was, as
    gmapping does; a 0-row array skips this.
    """
    h, w = logodds.shape
    sx = (px - x0) / res
    sy = (py - y0) / res
    for i in range(ranges.shape[0]):
        kind = kinds[i]
        if kind == 0:
            continue
        a = pyaw + angles[i]
        dx = math.cos(a)
        dy = math.sin(a)
        length = ranges[i] / res
        ex = sx + dx * length
        ey = sy + dy * length
        # a hit frees the cells up to one cell short of it: the last one or two cells before a
        # surface also hold the returns that fell short of it (range noise), and freeing them
        # erased the wall's front layer, leaving the back layer and a map grown behind the surface
        free_len = length
        if free_len < 0.0:
            free_len = 0.0
        cx = int(math.floor(sx))
        cy = int(math.floor(sy))
        tx_end = int(math.floor(sx + dx * free_len))
        ty_end = int(math.floor(sy + dy * free_len))
        step_x = 1 if dx > 0 else -1
        step_y = 1 if dy > 0 else -1
        if dx != 0.0:
            next_x = (cx + (1 if dx > 0 else 0) - sx) / dx
            delta_x = abs(1.0 / dx)
        else:
            next_x = np.inf
            delta_x = np.inf
        if dy != 0.0:
            next_y = (cy + (1 if dy > 0 else 0) - sy) / dy
            delta_y = abs(1.0 / dy)
        else:
            next_y = np.inf
            delta_y = np.inf
        guard = abs(tx_end - cx) + abs(ty_end - cy) + 2
        for _ in range(guard):
            if cx == tx_end and cy == ty_end:
                break
            if 0 <= cx < w and 0 <= cy < h:
                v = logodds[cy, cx] + l_free
                logodds[cy, cx] = v if v > l_min else l_min
            if next_x < next_y:
                next_x += delta_x
                cx += step_x
            else:
                next_y += delta_y
                cy += step_y
        if kind == 1:
            hx_cell = int(math.floor(ex))
            hy_cell = int(math.floor(ey))
            if 0 <= hx_cell < w and 0 <= hy_cell < h:
                v = logodds[hy_cell, hx_cell] + l_occ
                logodds[hy_cell, hx_cell] = v if v < l_max else l_max
                if hits.shape[0] > 0:
                    hits[hy_cell, hx_cell, 0] += (ex - hx_cell - 0.5) * res
                    hits[hy_cell, hx_cell, 1] += (ey - hy_cell - 0.5) * res
                    hits[hy_cell, hx_cell, 2] += 1.0
        elif 0 <= tx_end < w and 0 <= ty_end < h:
            v = logodds[ty_end, tx_end] + l_free
            logodds[ty_end, tx_end] = v if v > l_min else l_min


#: A beam kind of the tiled maps alone: its end cell is a hit, and the cells before it are not
#: touched (slam_gmapping's particle maps, ``GmappingConfig.particle_map = "hits"``).
HIT_ONLY = 3

#: log2 of a tile's side in cells (gmapping's default patch magnitude, 5: 32 x 32 cells).
TILE_SHIFT = 5
TILE = 1 << TILE_SHIFT
_MASK = TILE - 1


@njit(cache=True)
def tile_value(table, pool, r, c):
    """The log-odds of cell (r, c) of the map ``table`` (0 where no tile was ever written)."""
    k = table[r >> TILE_SHIFT, c >> TILE_SHIFT]
    if k < 0:
        return np.float32(0.0)
    return pool[k, ((r & _MASK) << TILE_SHIFT) | (c & _MASK)]


@njit(cache=True)
def _writable_tile(table, pool, refs, granted, olds, used, tr, tc):
    """The pool slot of tile (tr, tc) this particle may write: its own, or a copy of the tile it
    shares (or a zeroed tile where it had none) taken from its granted slots (copy on write).
    ``refs`` are the counts before this pass: a slot granted in it counts 0, so it is writable."""
    k = table[tr, tc]
    if k >= 0 and refs[k] <= 1:
        return k
    slot = granted[used[0]]
    olds[used[0]] = k
    used[0] += 1
    # cell by cell: an array view here would cost a reference count per visited cell
    if k >= 0:
        for q in range(pool.shape[1]):
            pool[slot, q] = pool[k, q]
    else:
        for q in range(pool.shape[1]):
            pool[slot, q] = 0.0
    table[tr, tc] = slot
    return slot


@njit(cache=True)
def _free_cell(table, pool, refs, granted, olds, used, r, c, l_free, l_min):
    """A beam's free update of cell (r, c), copying its tile first if it is shared. The loop
    over a beam's cells spells this out instead of calling it: the call, even inlined, made the
    traversal twenty times slower."""
    tr = r >> TILE_SHIFT
    tc = c >> TILE_SHIFT
    q = ((r & _MASK) << TILE_SHIFT) | (c & _MASK)
    k = table[tr, tc]
    old = np.float32(0.0) if k < 0 else pool[k, q]
    v = old + l_free
    v = v if v > l_min else l_min
    if v != old:
        k = _writable_tile(table, pool, refs, granted, olds, used, tr, tc)
        pool[k, q] = v


@njit(cache=True)
def integrate_tiled(
    table, pool, refs, granted, olds, used, htable, hpool, hrefs, hgranted, holds, hused, first, h, w, x0, y0,
    res, px, py, pyaw, ranges, angles, kinds, l_occ, l_free, l_min, l_max,
):  # fmt: skip
    """:func:`integrate_scan` on one particle's tiled map, from beam ``first`` on; the same cell
    updates, in the same order. A write that would not change a cell (one already at the clamp
    the update pushes towards) is skipped, so a tile whose cells keep their values is not copied.

    The tiles copied come from ``granted`` (``used[0]`` taken so far; ``olds`` records the tile
    each replaced, -1 for none) and ``hgranted`` for the hit sums. Stops before a beam that could
    need more slots than remain and returns its index (the caller grants more and resumes there),
    else -1.
    """
    sx = (px - x0) / res
    sy = (py - y0) / res
    for i in range(first, ranges.shape[0]):
        kind = kinds[i]
        if kind == 0:
            continue
        a = pyaw + angles[i]
        dx = math.cos(a)
        dy = math.sin(a)
        length = ranges[i] / res
        ex = sx + dx * length
        ey = sy + dy * length
        free_len = length
        if free_len < 0.0:
            free_len = 0.0
        cx = int(math.floor(sx))
        cy = int(math.floor(sy))
        tx_end = int(math.floor(sx + dx * free_len))
        ty_end = int(math.floor(sy + dy * free_len))
        if kind == HIT_ONLY:  # no traversal: the end cell alone, as a hit, in one tile
            tx_end = cx
            ty_end = cy
            bound = 1
        else:  # a beam crosses at most this many tiles (its end cell's included)
            bound = (abs(tx_end - cx) >> TILE_SHIFT) + (abs(ty_end - cy) >> TILE_SHIFT) + 4
        if used[0] + bound > granted.shape[0] or hused[0] + 1 > hgranted.shape[0]:
            return i
        step_x = 1 if dx > 0 else -1
        step_y = 1 if dy > 0 else -1
        if dx != 0.0:
            next_x = (cx + (1 if dx > 0 else 0) - sx) / dx
            delta_x = abs(1.0 / dx)
        else:
            next_x = np.inf
            delta_x = np.inf
        if dy != 0.0:
            next_y = (cy + (1 if dy > 0 else 0) - sy) / dy
            delta_y = abs(1.0 / dy)
        else:
            next_y = np.inf
            delta_y = np.inf
        guard = abs(tx_end - cx) + abs(ty_end - cy) + 2
        for _ in range(guard):
            if cx == tx_end and cy == ty_end:
                break
            if 0 <= cx < w and 0 <= cy < h:
                tr = cy >> TILE_SHIFT
                tc = cx >> TILE_SHIFT
                q = ((cy & _MASK) << TILE_SHIFT) | (cx & _MASK)
                k = table[tr, tc]
                old = np.float32(0.0) if k < 0 else pool[k, q]
                v = old + l_free
                v = v if v > l_min else l_min
                if v != old:
                    if k < 0 or refs[k] > 1:
                        k = _writable_tile(table, pool, refs, granted, olds, used, tr, tc)
                    pool[k, q] = v
            if next_x < next_y:
                next_x += delta_x
                cx += step_x
            else:
                next_y += delta_y
                cy += step_y
        if kind == 1 or kind == HIT_ONLY:
            hx_cell = int(math.floor(ex))
            hy_cell = int(math.floor(ey))
            if 0 <= hx_cell < w and 0 <= hy_cell < h:
                tr = hy_cell >> TILE_SHIFT
                tc = hx_cell >> TILE_SHIFT
                q = ((hy_cell & _MASK) << TILE_SHIFT) | (hx_cell & _MASK)
                k = table[tr, tc]
                old = np.float32(0.0) if k < 0 else pool[k, q]
                v = old + l_occ
                v = v if v < l_max else l_max
                if v != old:
                    k = _writable_tile(table, pool, refs, granted, olds, used, tr, tc)
                    pool[k, q] = v
                k = _writable_tile(htable, hpool, hrefs, hgranted, holds, hused, tr, tc)
                hpool[k, 3 * q] += (ex - hx_cell - 0.5) * res
                hpool[k, 3 * q + 1] += (ey - hy_cell - 0.5) * res
                hpool[k, 3 * q + 2] += 1.0
        elif 0 <= tx_end < w and 0 <= ty_end < h:
            _free_cell(table, pool, refs, granted, olds, used, ty_end, tx_end, l_free, l_min)
    return -1


@njit(cache=True, parallel=True)
def integrate_particles_tiled(
    active, tables, pool, refs, granted, olds, used, htables, hpool, hrefs, hgranted, holds, hused, first,
    h, w, x0, y0, res, poses, ranges, angles, kinds, l_occ, l_free, l_min, l_max,
):  # fmt: skip
    """:func:`integrate_tiled` for the particles ``active``, in parallel, each with its own slots
    (row ``j`` of ``granted`` etc. for ``active[j]``), so no two write the same tile; sets
    ``first[j]`` to where each stopped (-1: done)."""
    for j in prange(active.shape[0]):
        i = active[j]
        first[j] = integrate_tiled(
            tables[i], pool, refs, granted[j], olds[j], used[j : j + 1], htables[i], hpool, hrefs,
            hgranted[j], holds[j], hused[j : j + 1], first[j], h, w, x0, y0, res, poses[i, 0], poses[i, 1],
            poses[i, 2], ranges, angles, kinds, l_occ, l_free, l_min, l_max,
        )  # fmt: skip

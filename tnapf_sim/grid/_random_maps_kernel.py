"""The clustered obstacle generator's growth loop, compiled: the same draws from the same
numpy ``Generator`` in the same order as the loop it replaced (numba's ``Generator.random`` and
``integers`` share the generator's state and follow numpy's algorithms), so every map, Table 1's
included, is the same cell for cell; only the time changes (a 150 x 150 map took tens of ms in
Python)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numba import njit

from tnapf_sim.grid import KERNEL_SOURCES
from tnapf_sim.kernel_cache import key_cache_on_content

# keyed on the content of the grid package's kernel files (see KERNEL_SOURCES)
key_cache_on_content(Path(__file__).resolve().parent, KERNEL_SOURCES)


@njit(cache=True)
def grow_clusters(allowed, count, p_seed, rng):
    """``count`` obstacles on the ``allowed`` cells of a boolean mask: each new obstacle is, with
    probability ``1 - p_seed``, a random cell of the frontier (free allowed cells 4-adjacent to an
    obstacle, drawn without replacement and skipped when taken since), else a random allowed cell
    that is still free (the seed of a new blob)."""
    h, w = allowed.shape
    blocked = np.zeros((h, w), np.bool_)
    free_r, free_c = np.nonzero(allowed)  # row-major, as np.argwhere lists them
    n_free = free_r.shape[0]
    if count > n_free:
        raise ValueError("more obstacles asked for than allowed cells")
    # every obstacle adds at most 4 frontier cells
    front_r = np.empty(4 * count + 4, np.int64)
    front_c = np.empty(4 * count + 4, np.int64)
    n_front = 0
    placed = 0
    while placed < count:
        found = False
        cr = 0
        cc = 0
        if n_front > 0 and rng.random() >= p_seed:
            while n_front > 0 and not found:
                j = rng.integers(0, n_front)
                last = n_front - 1
                tr, tc = front_r[j], front_c[j]
                front_r[j], front_c[j] = front_r[last], front_c[last]
                front_r[last], front_c[last] = tr, tc
                n_front = last
                if allowed[tr, tc] and not blocked[tr, tc]:
                    cr, cc, found = tr, tc, True
        while not found:  # a free allowed cell exists while placed < count <= n_free
            j = rng.integers(0, n_free)
            if not blocked[free_r[j], free_c[j]]:
                cr, cc, found = free_r[j], free_c[j], True
        blocked[cr, cc] = True
        placed += 1
        for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            nr, nc = cr + dr, cc + dc
            if 0 <= nr < h and 0 <= nc < w and allowed[nr, nc] and not blocked[nr, nc]:
                front_r[n_front] = nr
                front_c[n_front] = nc
                n_front += 1
    return blocked

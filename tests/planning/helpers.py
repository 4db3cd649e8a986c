"""Helpers the planning and navigation tests share (not tests themselves)."""

import math

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

#: TNAPF's options that differ between the paper's reading (the defaults) and the earlier
#: interpretation choices kept for ablation; docs/algorithm.md gives the paper's sentence for each.
TNAPF_LEGACY_OPTIONS = {
    "region_radius": 3,
    "local_search": "open_list",
    "line": "first_hit",
    "loops": "revisits",
}

#: How far above the octile optimum an any-angle path may be (relative), as measured on the
#: tests' 10,000 generated maps (see tnapf_sim/planning/anyangle.py's docstring).
OVER_OPTIMUM = {"theta_star": 1e-9, "lazy_theta_star": 0.172}

MOVES = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]


def worst_spur(path):
    """The largest number of steps along the path between two cells within one cell (Chebyshev)
    of each other: 1 for a path that never comes back near where it was."""
    p = np.asarray(path)
    near = np.abs(p[:, None, :] - p[None, :, :]).max(axis=2) <= 1
    i, j = np.nonzero(np.triu(near, 1))
    return int((j - i).max(initial=0))


def reachable(blocked, start, goal, policy):
    structure = ndimage.generate_binary_structure(2, 2 if policy == "allow" else 1)
    labels, _ = ndimage.label(~blocked, structure)
    return labels[start] != 0 and labels[start] == labels[goal]


def distances(blocked, sources, policy):
    """Shortest 8-neighbour path lengths (straight 1, diagonal sqrt 2) from each source cell to every
    cell, by scipy's Dijkstra: an array (len(sources), H, W), inf where a cell is out of reach."""
    h, w = blocked.shape
    rows, cols, cost = [], [], []
    free = ~blocked
    for dr, dc in MOVES:
        r0, r1 = max(0, -dr), min(h, h - dr)
        c0, c1 = max(0, -dc), min(w, w - dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc and policy != "allow":
            a = free[r0 + dr : r1 + dr, c0:c1]
            b = free[r0:r1, c0 + dc : c1 + dc]
            ok &= (a & b) if policy == "forbid" else (a | b)
        rr, cc = np.nonzero(ok)
        rows.append((rr + r0) * w + cc + c0)
        cols.append((rr + r0 + dr) * w + cc + c0 + dc)
        cost.append(np.full(len(rr), math.sqrt(2.0) if dr and dc else 1.0))
    graph = coo_matrix(
        (np.concatenate(cost), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w,) * 2
    )
    field = dijkstra(graph.tocsr(), indices=[r * w + c for r, c in sources])
    return field.reshape(len(sources), h, w)


def optimum(blocked, start, goal, policy):
    """Shortest 8-neighbour path length from start to goal (see `distances`)."""
    return distances(blocked, [start], policy)[0][goal]


POLICIES = ("forbid", "allow_one", "allow")


def uniform_problems(tag, maps, max_side, max_density, crowded="clear"):
    """``maps`` uniform random maps, each from its own seed ``[tag, i]``: sides 2 to ``max_side - 1``,
    a density drawn up to ``max_density``, two distinct free cells and a corner rule (cycling).
    A map with fewer than two free cells is cleared (``crowded="clear"``) or left out ("skip").
    Yields ``(i, blocked, start, goal, policy)``."""
    for i in range(maps):
        rng = np.random.default_rng([tag, i])
        h, w = (int(v) for v in rng.integers(2, max_side, 2))
        blocked = rng.random((h, w)) < float(rng.uniform(0.0, max_density))
        free = np.argwhere(~blocked)
        if len(free) < 2:
            if crowded == "skip":
                continue
            blocked[:] = False
            free = np.argwhere(~blocked)
        a, b = rng.choice(len(free), 2, replace=False)
        yield i, blocked, tuple(map(int, free[a])), tuple(map(int, free[b])), POLICIES[i % 3]

"""Helpers the planning and navigation tests share (not tests themselves)."""

import numpy as np


def worst_spur(path):
    """The largest number of steps along the path between two cells within one cell (Chebyshev)
    of each other: 1 for a path that never comes back near where it was."""
    p = np.asarray(path)
    near = np.abs(p[:, None, :] - p[None, :, :]).max(axis=2) <= 1
    i, j = np.nonzero(np.triu(near, 1))
    return int((j - i).max(initial=0))

"""Independent check of a planned cell path (used by tests and the benchmark CLIs)."""

from __future__ import annotations

import math

import numpy as np


def path_problem(
    blocked: np.ndarray,
    path: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    corner_cutting: str = "forbid",
) -> str | None:
    """Return why ``path`` is not a legal 8-neighbour path from start to goal, or None if it is."""
    blocked = np.asarray(blocked, dtype=bool)
    path = np.asarray(path)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) == 0:
        return f"path must be a non-empty (N, 2) array, got shape {path.shape}"
    if tuple(path[0]) != tuple(start) or tuple(path[-1]) != tuple(goal):
        return f"path runs {tuple(path[0])} -> {tuple(path[-1])}, expected {start} -> {goal}"
    h, w = blocked.shape
    if (path[:, 0] < 0).any() or (path[:, 0] >= h).any() or (path[:, 1] < 0).any() or (path[:, 1] >= w).any():
        return "path leaves the grid"
    hit = blocked[path[:, 0], path[:, 1]]
    if hit.any():
        return f"path enters blocked cell {tuple(path[np.argmax(hit)])}"
    steps = np.diff(path, axis=0)
    if len(steps) and (np.abs(steps).max() > 1 or (np.abs(steps).sum(axis=1) == 0).any()):
        return "path has a step that is not between 8-neighbours"
    if corner_cutting != "allow":
        for (r, c), (dr, dc) in zip(path[:-1], steps, strict=True):
            if dr and dc:
                a, b = blocked[r + dr, c], blocked[r, c + dc]
                if (corner_cutting == "forbid" and (a or b)) or (a and b):
                    return f"diagonal step from {(int(r), int(c))} cuts a corner"
    return None


def path_length_cells(path: np.ndarray) -> float:
    """Length of an 8-neighbour cell path in cell edges (straight 1, diagonal sqrt 2)."""
    steps = np.abs(np.diff(np.asarray(path), axis=0)).sum(axis=1)
    return float((steps == 1).sum() + math.sqrt(2.0) * (steps == 2).sum())

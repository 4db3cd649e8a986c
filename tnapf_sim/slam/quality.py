"""How good a built map and an estimated trajectory are, against the ground truth."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from tnapf_sim.grid.occupancy import OccupancyGrid

_EIGHT = np.ones((3, 3), dtype=bool)


def observable_obstacles(truth: OccupancyGrid, start_cell: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(occupied cells bordering the free space the robot can reach, that reachable free space).

    A mapper can only ever see surfaces that face the space it moves in: the inside walls of a
    closed room or the back of an outer wall are not in the reference.
    """
    free = truth.free
    labels, _ = ndimage.label(free, structure=_EIGHT)
    label = labels[start_cell]
    if label == 0:
        raise ValueError(f"start cell {start_cell} is not free in the ground truth")
    reachable = labels == label
    surface = truth.occupied & ndimage.binary_dilation(reachable, structure=_EIGHT)
    return surface, reachable


def map_quality(mapped: OccupancyGrid, truth: OccupancyGrid, start_cell: tuple[int, int]) -> dict[str, float]:
    """Occupied-cell precision / recall / F1 with a 1-cell tolerance, free-space IoU, mean error.

    - precision: mapped occupied cells within one cell (8-neighbourhood) of a true occupied cell;
    - recall: observable true obstacle surface cells within one cell of a mapped occupied cell;
    - iou_free: mapped free cells against the reachable true free space;
    - mean_obstacle_error_m: mean distance from mapped occupied cell centres to the nearest true
      occupied cell centre.

    Both grids must have the same geometry (build ``truth`` with ``rasterize_like``).
    """
    if mapped.shape != truth.shape or mapped.resolution != truth.resolution or mapped.origin != truth.origin:
        raise ValueError("mapped and true grids must share shape, resolution and origin")
    surface, reachable = observable_obstacles(truth, start_cell)
    occ = mapped.occupied
    near_truth = ndimage.binary_dilation(truth.occupied, structure=_EIGHT)
    near_mapped = ndimage.binary_dilation(occ, structure=_EIGHT)
    n_occ = int(occ.sum())
    n_ref = int(surface.sum())
    precision = float((occ & near_truth).sum() / n_occ) if n_occ else 0.0
    recall = float((surface & near_mapped).sum() / n_ref) if n_ref else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    free = mapped.free
    union = int((free | reachable).sum())
    iou = float((free & reachable).sum() / union) if union else 0.0
    if n_occ and truth.occupied.any():
        dist = ndimage.distance_transform_edt(~truth.occupied, sampling=truth.resolution)
        mean_err = float(dist[occ].mean())
    else:
        mean_err = float("nan")
    return {
        "occupied_precision": precision,
        "occupied_recall": recall,
        "occupied_f1": f1,
        "iou_free": iou,
        "mean_obstacle_error_m": mean_err,
        "mapped_occupied_cells": n_occ,
        "reference_surface_cells": n_ref,
    }


def ate_rmse(estimate: np.ndarray, truth: np.ndarray) -> float:
    """Absolute trajectory error: RMSE of the position differences (m), poses paired in order.

    No alignment is applied: the map and odom frames both start at the true start pose.
    """
    est = np.asarray(estimate, dtype=float)[:, :2]
    ref = np.asarray(truth, dtype=float)[:, :2]
    if est.shape != ref.shape or len(est) == 0:
        raise ValueError(f"trajectories must be non-empty and paired, got {est.shape} and {ref.shape}")
    return float(np.sqrt(np.mean(np.sum((est - ref) ** 2, axis=1))))

"""How good a built map and an estimated trajectory are, against the ground truth."""

from __future__ import annotations

import math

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
    est, ref = _paired_positions(estimate, truth)
    return float(np.sqrt(np.mean(np.sum((est - ref) ** 2, axis=1))))


def _paired_positions(estimate: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    est = np.asarray(estimate, dtype=float)[:, :2]
    ref = np.asarray(truth, dtype=float)[:, :2]
    if est.shape != ref.shape or len(est) == 0:
        raise ValueError(f"trajectories must be non-empty and paired, got {est.shape} and {ref.shape}")
    return est, ref


def ate_aligned_rmse(estimate: np.ndarray, truth: np.ndarray) -> float:
    """ATE after the rigid motion (rotation and translation, no scale) that best lays the
    estimate's positions on the reference's: the benchmark's ATE (evo_ape ``--align``, the TUM
    benchmark's definition, Horn / Umeyama alignment) and not :func:`ate_rmse`'s start-anchored
    one. Aligning forgives an error shared by the whole trajectory (a heading error at the start
    turns every later pose about it), so it is never larger than :func:`ate_rmse`.
    """
    est, ref = _paired_positions(estimate, truth)
    e0, r0 = est - est.mean(axis=0), ref - ref.mean(axis=0)
    u, _, vt = np.linalg.svd(e0.T @ r0)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0  # a rotation, never a reflection
    rot = vt.T @ np.diag([1.0, d]) @ u.T
    moved = e0 @ rot.T + ref.mean(axis=0)
    return float(np.sqrt(np.mean(np.sum((moved - ref) ** 2, axis=1))))


def _pair_ids_by_path(xy: np.ndarray, delta: float) -> list[tuple[int, int]]:
    """Consecutive pose pairs about ``delta`` metres of path apart (evo's filter_pairs_by_path,
    consecutive mode): a pair ends where the path walked since its start first reaches ``delta``."""
    ids = [0]
    walked = 0.0
    for i in range(1, len(xy)):
        walked += float(np.linalg.norm(xy[i] - xy[i - 1]))
        if walked >= delta:
            ids.append(i)
            walked = 0.0
    return list(zip(ids, ids[1:], strict=False))


def rpe(estimate: np.ndarray, reference: np.ndarray, delta: float = 1.0) -> dict[str, float]:
    """Relative pose error per ``delta`` metres travelled, as evo's RPE defines it (``evo_rpe
    --delta 1 --delta_unit m``, consecutive pairs taken along the estimate's path): for each pair
    (i, j), E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) with Q the reference and P the estimate; the
    translation error is |t(E)| (m) and the rotation error the angle of E (degrees). Returns the
    RMSE and mean of both over the pairs, and the pair count.

    Poses are ``(n, 3)`` arrays of (x, y, yaw), paired in order.
    """
    est = np.asarray(estimate, dtype=float)
    ref = np.asarray(reference, dtype=float)
    if est.shape != ref.shape or est.ndim != 2 or est.shape[1] != 3:
        raise ValueError(f"trajectories must be paired (n, 3) poses, got {est.shape} and {ref.shape}")
    trans, rot = [], []
    for i, j in _pair_ids_by_path(est[:, :2], delta):
        q = _relative(ref[i], ref[j])
        p = _relative(est[i], est[j])
        e = _relative(q, p)
        trans.append(math.hypot(e[0], e[1]))
        rot.append(abs(math.degrees(e[2])))
    t, r = np.array(trans), np.array(rot)
    nan = float("nan")
    return {
        "rpe_translation_rmse_m": float(np.sqrt(np.mean(t**2))) if len(t) else nan,
        "rpe_translation_mean_m": float(t.mean()) if len(t) else nan,
        "rpe_rotation_rmse_deg": float(np.sqrt(np.mean(r**2))) if len(r) else nan,
        "rpe_rotation_mean_deg": float(r.mean()) if len(r) else nan,
        "rpe_pairs": len(t),
        "rpe_delta_m": delta,
    }


def _relative(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """Pose ``b`` in the frame of pose ``a`` (a^-1 b), yaw wrapped to (-pi, pi]."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    yaw = math.atan2(math.sin(b[2] - a[2]), math.cos(b[2] - a[2]))
    return c * dx + s * dy, -s * dx + c * dy, yaw

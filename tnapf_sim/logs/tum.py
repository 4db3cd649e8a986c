"""Trajectories as TUM files (``timestamp x y z qx qy qz qw``, one pose per line), which evo
(``evo_ape``, ``evo_traj``) and most SLAM tools read.

A run's ``--out DIR/trajectories/`` holds the mapping drive's SLAM estimate, raw odometry and
ground truth (at each filter update, so the three pair line by line), and for each navigation
drive the localisation estimate and ground truth at each control step. Timestamps are the
simulation clock of the drive (each drive starts at 0).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def tum_text(times: np.ndarray, poses: np.ndarray) -> str:
    """TUM lines of ``(n, 3)`` planar poses (x, y, yaw) at ``times``; z = 0, rotation about z."""
    times = np.asarray(times, dtype=float)
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(times) != len(poses):
        raise ValueError(f"expected n times and (n, 3) poses, got {times.shape} and {poses.shape}")
    lines = ["# timestamp x y z qx qy qz qw"]
    for t, (x, y, yaw) in zip(times, poses, strict=True):
        qz, qw = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        lines.append(f"{t:.9f} {x:.9f} {y:.9f} 0 0 0 {qz:.12f} {qw:.12f}")
    return "\n".join(lines) + "\n"


def trajectory_files(folder: Path, mapping=None, drives=None) -> dict[Path, str]:
    """The TUM files of a run: ``mapping_slam``, ``mapping_odometry`` and ``mapping_truth`` of a
    mapping result (if any), ``<planner>_estimate`` and ``<planner>_truth`` of each drive."""
    folder = Path(folder)
    files: dict[Path, str] = {}
    if mapping is not None:
        for name, poses in (
            ("slam", mapping.estimate),
            ("odometry", mapping.odometry),
            ("truth", mapping.truth_poses),
        ):
            files[folder / f"mapping_{name}.tum"] = tum_text(mapping.times, poses)
    for planner, drive in (drives or {}).items():
        files[folder / f"{planner}_estimate.tum"] = tum_text(drive.times, drive.estimate_poses)
        files[folder / f"{planner}_truth.tum"] = tum_text(drive.times, drive.true_poses)
    return files

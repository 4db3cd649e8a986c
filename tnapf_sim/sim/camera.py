"""An offscreen camera: PyBullet's TinyRenderer needs no display and no GPU."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from tnapf_sim.types import Pose2D


def chase_view(
    cid: int, pose: Pose2D, width: int, height: int, distance: float = 2.6, pitch_deg: float = -38.0
) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 image from behind and above the robot, looking where it heads."""
    view = p.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=[pose.x, pose.y, 0.1],
        distance=distance,
        yaw=math.degrees(pose.yaw) - 90.0,
        pitch=pitch_deg,
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=cid,
    )
    proj = p.computeProjectionMatrixFOV(
        fov=60.0, aspect=width / height, nearVal=0.05, farVal=20.0, physicsClientId=cid
    )
    _, _, rgba, _, _ = p.getCameraImage(
        width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

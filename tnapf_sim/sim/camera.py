"""An offscreen camera: PyBullet's TinyRenderer needs no display and no GPU."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.types import Pose2D

#: The height the camera looks at (the robot's middle) and the height of the ray that finds
#: what stands between the robot and the camera: below every wall, box and door, above the floor.
TARGET_Z = 0.1
PROBE_Z = 0.3
#: The probe starts this far from the robot's centre, outside its own body.
PROBE_START = KOBUKI_RADIUS + 0.05
#: How far the camera stays in front of whatever the probe hits.
WALL_MARGIN = 0.15


def chase_eye(
    cid: int, pose: Pose2D, distance: float = 2.6, pitch_deg: float = -38.0
) -> tuple[float, float, float]:
    """Where the chase camera stands: ``distance`` behind and above the robot at ``pitch_deg``,
    unless a wall (or any body) stands between, in which case it comes forward to just in front of
    it at the same height, looking down more steeply.

    Behind the robot at the start of the corridor's drives the camera stood outside the south wall
    and the view showed the wall's outside; kept at the same height, it still sees over the walls.

    Args:
        cid: the PyBullet client.
        pose: the robot's pose.
        distance: metres from the target point when nothing is in the way.
        pitch_deg: the downward angle then (negative: looking down).

    Returns:
        The eye's world ``(x, y, z)``.
    """
    back_x, back_y = -math.cos(pose.yaw), -math.sin(pose.yaw)
    pitch = math.radians(abs(pitch_deg))
    behind = distance * math.cos(pitch)
    height = TARGET_Z + distance * math.sin(pitch)
    if behind > PROBE_START:
        start = [pose.x + PROBE_START * back_x, pose.y + PROBE_START * back_y, PROBE_Z]
        end = [pose.x + behind * back_x, pose.y + behind * back_y, PROBE_Z]
        hit = p.rayTest(start, end, physicsClientId=cid)[0]
        if hit[0] >= 0:  # an object's id: something stands between
            reach = PROBE_START + hit[2] * (behind - PROBE_START)
            behind = max(0.0, min(behind, reach - WALL_MARGIN))
    return pose.x + behind * back_x, pose.y + behind * back_y, height


def chase_view(
    cid: int, pose: Pose2D, width: int, height: int, distance: float = 2.6, pitch_deg: float = -38.0
) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 image from behind and above the robot, looking where it
    heads, from :func:`chase_eye`."""
    eye = chase_eye(cid, pose, distance, pitch_deg)
    # up: the heading tilted upwards, never along the line of sight even looking straight down
    up = [math.cos(pose.yaw), math.sin(pose.yaw), 1.0]
    view = p.computeViewMatrix(
        cameraEyePosition=list(eye),
        cameraTargetPosition=[pose.x, pose.y, TARGET_Z],
        cameraUpVector=up,
        physicsClientId=cid,
    )
    proj = p.computeProjectionMatrixFOV(
        fov=60.0, aspect=width / height, nearVal=0.05, farVal=20.0, physicsClientId=cid
    )
    _, _, rgba, _, _ = p.getCameraImage(
        width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

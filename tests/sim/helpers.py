"""Worlds and exact references for the simulator tests."""

from __future__ import annotations

import numpy as np

from tnapf_sim.types import Pose2D
from tnapf_sim.world.geometry import ConvexPiece
from tnapf_sim.world.spec import Bounds, Box, Wall, WorldSpec

ORIGIN = Pose2D(0.0, 0.0, 0.0)
ROOM_START = Pose2D(1.3, 1.1, 0.4)


def open_floor(start: Pose2D = ORIGIN) -> WorldSpec:
    return WorldSpec("open", Bounds(-6, -6, 6, 6), start, Pose2D(5.0, 5.0))


def box_room(start: Pose2D = ROOM_START) -> WorldSpec:
    """A 4 m x 3 m room (inner faces at x = 0, 4 and y = 0, 3) with a crate in it."""
    outline = ((-0.05, -0.05), (4.05, -0.05), (4.05, 3.05), (-0.05, 3.05))
    return WorldSpec(
        "box_room",
        Bounds(-0.1, -0.1, 4.1, 3.1),
        start,
        Pose2D(3.5, 2.5),
        walls=(Wall(outline, thickness=0.1, height=0.6, closed=True),),
        obstacles=(Box((2.8, 1.0), (0.5, 0.3), yaw=0.5, height=0.6),),
    )


def exact_ranges(
    world: WorldSpec, position: np.ndarray, rotation: np.ndarray, angles: np.ndarray
) -> np.ndarray:
    """Distance along each 3-D beam to the first solid face or the floor (inf if none)."""
    local = np.column_stack((np.cos(angles), np.sin(angles), np.zeros_like(angles)))
    dirs = local @ rotation.T
    out = np.full(len(angles), np.inf)
    px, py, pz = position
    for k, (dx, dy, dz) in enumerate(dirs):
        best = -pz / dz if dz < -1e-12 else np.inf
        for piece in world.pieces:
            assert isinstance(piece, ConvexPiece)
            v = piece.vertices
            for i in range(len(v)):
                a, b = v[i], v[(i + 1) % len(v)]
                ex, ey = b - a
                den = dx * ey - dy * ex
                if abs(den) < 1e-15:
                    continue
                s = ((a[0] - px) * ey - (a[1] - py) * ex) / den
                u = ((a[0] - px) * dy - (a[1] - py) * dx) / den
                if s > 0 and 0 <= u <= 1 and 0 <= pz + s * dz <= piece.height:
                    best = min(best, s)
        out[k] = best
    return out

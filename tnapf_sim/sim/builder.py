"""Build a WorldSpec into static PyBullet bodies."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from tnapf_sim.world.geometry import ConvexPiece, DiscPiece, Piece
from tnapf_sim.world.spec import WorldSpec

#: Bullet pads convex hull shapes with this collision margin (measured: a ray at a 1 m mesh face
#: hits 1 mm early); hull pieces are shrunk by it so rays and contacts meet the true face.
HULL_MARGIN = 0.001

WALL_RGBA = (0.72, 0.72, 0.70, 1.0)
OBSTACLE_RGBA = (0.62, 0.42, 0.26, 1.0)
FLOOR_RGBA = (0.93, 0.93, 0.90, 1.0)


def _as_box(v: np.ndarray) -> tuple[tuple[float, float], tuple[float, float], float] | None:
    """(centre, half extents, yaw) if the convex piece is a rectangle, else None."""
    if len(v) != 4:
        return None
    e = np.roll(v, -1, axis=0) - v
    lengths = np.hypot(e[:, 0], e[:, 1])
    dots = np.einsum("ij,ij->i", e, np.roll(e, -1, axis=0))
    if np.any(np.abs(dots) > 1e-9 * lengths * np.roll(lengths, -1)):
        return None
    centre = v.mean(axis=0)
    yaw = math.atan2(e[0, 1], e[0, 0])
    return (float(centre[0]), float(centre[1])), (lengths[0] / 2.0, lengths[1] / 2.0), yaw


def shrink_convex(v: np.ndarray, d: float) -> np.ndarray:
    """Offset a counter-clockwise convex polygon's edges inwards by ``d``."""
    n = len(v)
    e = np.roll(v, -1, axis=0) - v
    normals = np.column_stack((-e[:, 1], e[:, 0])) / np.hypot(e[:, 0], e[:, 1])[:, None]
    offsets = np.einsum("ij,ij->i", normals, v) + d
    out = np.empty_like(v)
    for i in range(n):
        a, b = i - 1, i  # the two edges meeting at vertex i
        mat = np.array([normals[a], normals[b]])
        out[i] = np.linalg.solve(mat, [offsets[a], offsets[b]])
    return out


def _prism_mesh(v: np.ndarray, height: float) -> tuple[list[list[float]], list[int]]:
    n = len(v)
    verts = [[x, y, 0.0] for x, y in v] + [[x, y, height] for x, y in v]
    idx: list[int] = []
    for i in range(1, n - 1):
        idx += [0, i + 1, i]  # bottom, facing down
        idx += [n, n + i, n + i + 1]  # top, facing up
    for i in range(n):
        j = (i + 1) % n
        idx += [i, j, n + j, i, n + j, n + i]
    return verts, idx


def _piece_shapes(
    cid: int, piece: Piece, rgba: tuple[float, ...]
) -> tuple[int, int, list[float], list[float]]:
    """(collision shape, visual shape, base position, base orientation) of one piece."""
    h = piece.height
    if isinstance(piece, DiscPiece):
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=piece.radius, height=h, physicsClientId=cid)
        vis = p.createVisualShape(
            p.GEOM_CYLINDER, radius=piece.radius, length=h, rgbaColor=rgba, physicsClientId=cid
        )
        return col, vis, [piece.center[0], piece.center[1], h / 2.0], [0, 0, 0, 1]
    assert isinstance(piece, ConvexPiece)
    box = _as_box(piece.vertices)
    if box is not None:
        (cx, cy), (hx, hy), yaw = box
        half = [hx, hy, h / 2.0]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=cid)
        return col, vis, [cx, cy, h / 2.0], list(p.getQuaternionFromEuler([0, 0, yaw]))
    hull = shrink_convex(piece.vertices, HULL_MARGIN)
    verts, _ = _prism_mesh(hull, h - HULL_MARGIN)
    col = p.createCollisionShape(p.GEOM_MESH, vertices=verts, physicsClientId=cid)
    vverts, vidx = _prism_mesh(piece.vertices, h)
    vis = p.createVisualShape(p.GEOM_MESH, vertices=vverts, indices=vidx, rgbaColor=rgba, physicsClientId=cid)
    return col, vis, [0, 0, 0], [0, 0, 0, 1]


def build_world(cid: int, world: WorldSpec) -> tuple[int, dict[int, str]]:
    """Create the floor and every solid of ``world``.

    Returns:
        The floor's body id and a map from each obstacle body id to its label in the world file.
    """
    floor_col = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
    b = world.bounds
    floor_vis = p.createVisualShape(
        p.GEOM_BOX,
        halfExtents=[b.width / 2 + 0.5, b.height / 2 + 0.5, 0.001],
        visualFramePosition=[(b.xmin + b.xmax) / 2, (b.ymin + b.ymax) / 2, -0.001],
        rgbaColor=FLOOR_RGBA,
        physicsClientId=cid,
    )
    floor = p.createMultiBody(0, floor_col, floor_vis, physicsClientId=cid)
    p.changeDynamics(floor, -1, lateralFriction=1.0, physicsClientId=cid)
    labels: dict[int, str] = {}
    for piece in world.pieces:
        labels[piece_body(cid, piece)] = piece.label
    return floor, labels


def piece_body(cid: int, piece: Piece) -> int:
    """A static body for one solid piece (a wall segment, an obstacle or a part of one)."""
    rgba = WALL_RGBA if piece.label.startswith("walls") else OBSTACLE_RGBA
    col, vis, pos, orn = _piece_shapes(cid, piece, rgba)
    return p.createMultiBody(0, col, vis, basePosition=pos, baseOrientation=orn, physicsClientId=cid)

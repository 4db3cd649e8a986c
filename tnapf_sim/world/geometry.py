"""Planar solids of a world: convex polygons and discs, polygon decomposition and distances.

Everything a world contains is reduced to convex pieces (walls and boxes are rectangles, a concave
polygon is split into convex parts) or discs, because that is what both the physics engine's
collision shapes and the exact rasteriser handle well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from tnapf_sim.kernel_cache import key_cache_on_content

# numba's cache of this file's kernel is keyed on the file's content, not its modification time,
# so that a cache compiled in another tree (a wheel's build, tnapf_sim.precompile) is valid here
key_cache_on_content(Path(__file__).resolve().parent, (Path(__file__).resolve(),))

_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class ConvexPiece:
    """A convex prism standing on the floor: counter-clockwise ``(n, 2)`` vertices, height (m)."""

    vertices: np.ndarray
    height: float
    label: str

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=float).reshape(-1, 2)
        v.setflags(write=False)
        object.__setattr__(self, "vertices", v)

    def bounds(self) -> tuple[float, float, float, float]:
        (x0, y0), (x1, y1) = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return float(x0), float(y0), float(x1), float(y1)

    def distance(self, x: float, y: float) -> float:
        """Distance (m) from a point to this piece; 0 on or inside it."""
        return convex_distance(self.vertices, x, y)


@dataclass(frozen=True)
class DiscPiece:
    """An upright cylinder standing on the floor."""

    center: tuple[float, float]
    radius: float
    height: float
    label: str

    def bounds(self) -> tuple[float, float, float, float]:
        cx, cy = self.center
        return cx - self.radius, cy - self.radius, cx + self.radius, cy + self.radius

    def distance(self, x: float, y: float) -> float:
        return max(0.0, math.hypot(x - self.center[0], y - self.center[1]) - self.radius)


Piece = ConvexPiece | DiscPiece


def signed_area(vertices: np.ndarray) -> float:
    """Shoelace area: positive for counter-clockwise vertex order."""
    v = np.asarray(vertices, dtype=float)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def rectangle(center: tuple[float, float], size: tuple[float, float], yaw: float = 0.0) -> np.ndarray:
    """Counter-clockwise corners of a ``size = (length along yaw, width)`` rectangle."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(center, dtype=float)


def wall_rectangle(a: tuple[float, float], b: tuple[float, float], thickness: float) -> np.ndarray:
    """Rectangle of a wall segment, lengthened by half its thickness at both ends.

    The extension makes consecutive segments of a polyline meet with a closed corner instead of
    leaving a notch a lidar beam could slip through.
    """
    ax, ay = a
    bx, by = b
    length = math.hypot(bx - ax, by - ay)
    yaw = math.atan2(by - ay, bx - ax)
    return rectangle(((ax + bx) / 2.0, (ay + by) / 2.0), (length + thickness, thickness), yaw)


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _segments_cross(p1, p2, q1, q2) -> bool:
    """Whether two closed segments share any point (touching counts)."""
    d1, d2 = _cross(q1, q2, p1), _cross(q1, q2, p2)
    d3, d4 = _cross(p1, p2, q1), _cross(p1, p2, q2)
    if ((d1 > _EPS and d2 < -_EPS) or (d1 < -_EPS and d2 > _EPS)) and (
        (d3 > _EPS and d4 < -_EPS) or (d3 < -_EPS and d4 > _EPS)
    ):
        return True

    def on_segment(a, b, p) -> bool:
        return (
            abs(_cross(a, b, p)) <= _EPS
            and min(a[0], b[0]) - _EPS <= p[0] <= max(a[0], b[0]) + _EPS
            and min(a[1], b[1]) - _EPS <= p[1] <= max(a[1], b[1]) + _EPS
        )

    return (
        on_segment(q1, q2, p1) or on_segment(q1, q2, p2) or on_segment(p1, p2, q1) or on_segment(p1, p2, q2)
    )


def simple_polygon_problem(vertices: np.ndarray) -> str | None:
    """Why ``vertices`` is not a simple polygon (None if it is)."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    for i in range(n):
        for j in range(i + 1, n):
            if np.allclose(v[i], v[j], atol=1e-12):
                return f"vertices {i} and {j} coincide"
    for i in range(n):
        a1, a2 = v[i], v[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or j == (i + 1) % n:
                continue  # adjacent edges share a vertex by construction
            if _segments_cross(a1, a2, v[j], v[(j + 1) % n]):
                return f"edges {i} and {j} cross"
    if abs(signed_area(v)) <= 1e-12:
        return "the polygon has zero area"
    return None


def _is_convex(poly: np.ndarray) -> bool:
    n = len(poly)
    return all(_cross(poly[i], poly[(i + 1) % n], poly[(i + 2) % n]) >= -_EPS for i in range(n))


def _triangulate(v: np.ndarray) -> list[list[int]]:
    """Ear clipping of a simple counter-clockwise polygon into vertex-index triangles."""
    idx = list(range(len(v)))
    triangles: list[list[int]] = []
    guard = 0
    while len(idx) > 3:
        guard += 1
        if guard > 10 * len(v) ** 2:  # cannot happen for a simple polygon; never loop forever
            raise ValueError("polygon could not be triangulated")
        n = len(idx)
        for k in range(n):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % n]
            a, b, c = v[i0], v[i1], v[i2]
            if _cross(a, b, c) <= _EPS:
                continue  # reflex or degenerate corner is no ear
            inside = False
            for j in idx:
                if j in (i0, i1, i2):
                    continue
                p = v[j]
                if _cross(a, b, p) >= -_EPS and _cross(b, c, p) >= -_EPS and _cross(c, a, p) >= -_EPS:
                    inside = True
                    break
            if not inside:
                triangles.append([i0, i1, i2])
                idx.pop(k)
                break
        else:
            raise ValueError("polygon could not be triangulated")
    triangles.append(idx)
    return triangles


def convex_decomposition(vertices: np.ndarray) -> list[np.ndarray]:
    """Split a simple polygon into convex counter-clockwise parts.

    Ear clipping, then Hertel-Mehlhorn merging: two parts sharing an edge are joined whenever the
    union stays convex. The result has at most four times the optimal number of parts, which for
    hand-written obstacles means a handful of collision shapes.
    """
    v = np.asarray(vertices, dtype=float)
    if signed_area(v) < 0:
        v = v[::-1]
    if _is_convex(v):
        return [v.copy()]
    parts = _triangulate(v)
    merged = True
    while merged:
        merged = False
        for a in range(len(parts)):
            for b in range(a + 1, len(parts)):
                pa, pb = parts[a], parts[b]
                shared = None
                for i in range(len(pa)):
                    e0, e1 = pa[i], pa[(i + 1) % len(pa)]
                    for j in range(len(pb)):
                        if pb[j] == e1 and pb[(j + 1) % len(pb)] == e0:
                            shared = (i, j)
                            break
                    if shared:
                        break
                if shared is None:
                    continue
                i, j = shared
                # walk pa from e1 round to e0, then pb from after e0 round to before e1
                ring = [pa[(i + 1 + k) % len(pa)] for k in range(len(pa))]
                ring += [pb[(j + 2 + k) % len(pb)] for k in range(len(pb) - 2)]
                if _is_convex(v[ring]):
                    parts[a] = ring
                    parts.pop(b)
                    merged = True
                    break
            if merged:
                break
    return [v[p].copy() for p in parts]


def point_in_convex(vertices: np.ndarray, x: float, y: float, margin: float = 0.0) -> bool:
    """Whether (x, y) is inside the convex polygon grown by ``margin``."""
    return convex_distance(vertices, x, y) <= margin


def convex_distance(vertices: np.ndarray, x: float, y: float) -> float:
    """Distance from a point to a counter-clockwise convex polygon (0 inside)."""
    v = np.asarray(vertices, dtype=float)
    a = v
    b = np.roll(v, -1, axis=0)
    e = b - a
    p = np.array([x, y])
    inside = np.all(e[:, 0] * (p[1] - a[:, 1]) - e[:, 1] * (p[0] - a[:, 0]) >= 0.0)
    if inside:
        return 0.0
    t = np.clip(np.einsum("ij,ij->i", p - a, e) / np.einsum("ij,ij->i", e, e), 0.0, 1.0)
    closest = a + t[:, None] * e
    return float(np.min(np.hypot(closest[:, 0] - x, closest[:, 1] - y)))


@njit(cache=True)
def _nearest_distance(x, y, a, e, ee, starts, ends, centres, radii):  # pragma: no cover - compiled
    best = np.inf
    for k in range(starts.shape[0]):
        inside = True
        for i in range(starts[k], ends[k]):
            dx = x - a[i, 0]
            dy = y - a[i, 1]
            if e[i, 0] * dy - e[i, 1] * dx < 0.0:
                inside = False
            t = (dx * e[i, 0] + dy * e[i, 1]) / ee[i]
            t = min(1.0, max(0.0, t))
            ox = dx - t * e[i, 0]
            oy = dy - t * e[i, 1]
            d2 = ox * ox + oy * oy
            if d2 < best:
                best = d2
        if inside:
            return 0.0
    best = np.sqrt(best)
    for k in range(radii.shape[0]):
        gap = np.hypot(x - centres[k, 0], y - centres[k, 1]) - radii[k]
        if gap < best:
            best = max(0.0, gap)
    return best


class DistanceQuery:
    """Distance from a point to a set of pieces, every edge and disc in one compiled loop.

    Used for the robot's clearance on every control step, where a loop over pieces in Python
    (or a chain of small numpy calls) would cost a sizeable share of the physics.
    """

    def __init__(self, pieces: tuple[Piece, ...] | list[Piece]) -> None:
        convex = [pc for pc in pieces if isinstance(pc, ConvexPiece)]
        discs = [pc for pc in pieces if isinstance(pc, DiscPiece)]
        counts = [len(pc.vertices) for pc in convex]
        if convex:
            self._a = np.ascontiguousarray(np.concatenate([pc.vertices for pc in convex]))
            b = np.concatenate([np.roll(pc.vertices, -1, axis=0) for pc in convex])
        else:
            self._a = b = np.zeros((0, 2))
        self._e = np.ascontiguousarray(b - self._a)
        self._ee = np.einsum("ij,ij->i", self._e, self._e)
        self._ends = np.cumsum(counts).astype(np.int64)
        self._starts = (self._ends - np.asarray(counts, dtype=np.int64)).astype(np.int64)
        self._centres = np.array([d.center for d in discs], dtype=float).reshape(-1, 2)
        self._radii = np.array([d.radius for d in discs], dtype=float)

    def distance(self, x: float, y: float) -> float:
        """Distance (m) to the nearest piece; 0 inside one; inf if there are none."""
        return float(
            _nearest_distance(
                float(x),
                float(y),
                self._a,
                self._e,
                self._ee,
                self._starts,
                self._ends,
                self._centres,
                self._radii,
            )
        )

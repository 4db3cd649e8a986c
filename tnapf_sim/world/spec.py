"""World files (``worlds/*.yaml``) validated into frozen dataclasses.

Schema (lengths in metres, angles in radians)::

    name: corridor                # optional, defaults to the file name
    description: free text        # optional
    bounds: {x: [xmin, xmax], y: [ymin, ymax]}
    walls:                        # optional; polylines of wall segments
      - {points: [[x, y], ...], thickness: 0.1, height: 0.5, closed: false}
    obstacles:                    # optional
      - {type: box, center: [x, y], size: [sx, sy], yaw: 0.0, height: 0.5, name: cabinet}
      - {type: cylinder, center: [x, y], radius: r, height: 0.5}
      - {type: polygon, vertices: [[x, y], ...], height: 0.5}    # may be concave
    start: {x: .., y: .., yaw: ..}
    goal: {x: .., y: .., yaw: ..}
    mapping_route: [[x, y], ...]  # optional; waypoints an operator drives to map the place
    doors:                        # optional; named doorways, open until a fault event closes them
      - {name: door_a, points: [[x, y], [x, y]], thickness: 0.05, height: 0.5}
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tnapf_sim.errors import InputFileError, suggest
from tnapf_sim.types import Pose2D
from tnapf_sim.world.geometry import (
    ConvexPiece,
    DiscPiece,
    DistanceQuery,
    Piece,
    convex_decomposition,
    rectangle,
    simple_polygon_problem,
    wall_rectangle,
)
from tnapf_sim.world.names import generated_shape, names_world_file
from tnapf_sim.yaml_reader import Node, load_yaml

DEFAULT_HEIGHT = 0.5
DEFAULT_WALL_THICKNESS = 0.1


@dataclass(frozen=True)
class Bounds:
    """The world's extent in metres (x to the right, y up, as the map frame)."""

    xmin: float
    ymin: float
    xmax: float
    ymax: float

    @property
    def width(self) -> float:
        return self.xmax - self.xmin

    @property
    def height(self) -> float:
        return self.ymax - self.ymin

    def contains(self, x: float, y: float) -> bool:
        return self.xmin <= x <= self.xmax and self.ymin <= y <= self.ymax


@dataclass(frozen=True)
class Wall:
    """A polyline wall (m), ``thickness`` wide and ``height`` tall; ``closed`` joins its ends."""

    points: tuple[tuple[float, float], ...]
    thickness: float = DEFAULT_WALL_THICKNESS
    height: float = DEFAULT_HEIGHT
    closed: bool = False

    def segments(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        pts = list(self.points)
        if self.closed:
            pts.append(pts[0])
        return list(zip(pts[:-1], pts[1:], strict=True))


@dataclass(frozen=True)
class Box:
    """A box obstacle: centre and size (m), yaw (rad), height (m) and an optional name."""

    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0
    height: float = DEFAULT_HEIGHT
    name: str = ""


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder obstacle: centre and radius (m), height (m) and an optional name."""

    center: tuple[float, float]
    radius: float
    height: float = DEFAULT_HEIGHT
    name: str = ""


@dataclass(frozen=True)
class Polygon:
    """A prism on a simple polygon (m, convex or not; split into convex parts for the
    simulator), ``height`` tall, with an optional name."""

    vertices: tuple[tuple[float, float], ...]
    height: float = DEFAULT_HEIGHT
    name: str = ""


Obstacle = Box | Cylinder | Polygon


@dataclass(frozen=True)
class Door:
    """A named doorway across ``points`` (a segment, m). It is open: not built, not mapped, not
    rasterised, until a fault event closes it, when it becomes a panel ``thickness`` wide."""

    name: str
    points: tuple[tuple[float, float], tuple[float, float]]
    thickness: float = 0.05
    height: float = DEFAULT_HEIGHT

    def panel(self) -> Box:
        (x0, y0), (x1, y1) = self.points
        length = float(np.hypot(x1 - x0, y1 - y0))
        yaw = float(np.arctan2(y1 - y0, x1 - x0))
        return Box(((x0 + x1) / 2, (y0 + y1) / 2), (length, self.thickness), yaw, self.height, self.name)


@dataclass(frozen=True)
class WorldSpec:
    """A validated world: everything needed to build it in a simulator or rasterise it."""

    name: str
    bounds: Bounds
    start: Pose2D
    goal: Pose2D
    walls: tuple[Wall, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    mapping_route: tuple[tuple[float, float], ...] = ()
    doors: tuple[Door, ...] = ()
    description: str = ""
    source: str = ""
    pieces: tuple[Piece, ...] = field(default=(), compare=False, repr=False)
    _distance: DistanceQuery | None = field(default=None, init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not self.pieces:
            object.__setattr__(self, "pieces", tuple(_pieces(self.walls, self.obstacles)))
        object.__setattr__(self, "_distance", DistanceQuery(self.pieces))

    def clearance(self, x: float, y: float) -> float:
        """Distance (m) from a point to the nearest solid; 0 inside one, inf in an empty world."""
        return self._distance.distance(x, y)  # type: ignore[union-attr]

    def piece_at(self, x: float, y: float) -> Piece | None:
        """The solid containing (x, y), if any."""
        return next((p for p in self.pieces if p.distance(x, y) <= 0.0), None)

    def with_obstacles(self, obstacles: tuple[Obstacle, ...]) -> WorldSpec:
        """The same world with ``obstacles`` in place of its own (what a fault event changes)."""
        return replace(self, obstacles=tuple(obstacles), pieces=())

    def door(self, name: str) -> Door:
        for door in self.doors:
            if door.name == name:
                return door
        raise KeyError(name)


def _label(kind: str, index: int, name: str = "") -> str:
    return f"{kind}[{index}]" + (f" ({name})" if name else "")


def _pieces(walls: tuple[Wall, ...], obstacles: tuple[Obstacle, ...]) -> list[Piece]:
    pieces: list[Piece] = []
    for i, wall in enumerate(walls):
        for k, (a, b) in enumerate(wall.segments()):
            label = f"walls[{i}]" + (f" segment {k}" if len(wall.points) > 2 or wall.closed else "")
            pieces.append(ConvexPiece(wall_rectangle(a, b, wall.thickness), wall.height, label))
    for i, ob in enumerate(obstacles):
        label = _label("obstacles", i, ob.name)
        if isinstance(ob, Box):
            pieces.append(ConvexPiece(rectangle(ob.center, ob.size, ob.yaw), ob.height, label))
        elif isinstance(ob, Cylinder):
            pieces.append(DiscPiece(ob.center, ob.radius, ob.height, label))
        else:
            parts = convex_decomposition(np.array(ob.vertices))
            for k, part in enumerate(parts):
                suffix = f" part {k}" if len(parts) > 1 else ""
                pieces.append(ConvexPiece(part, ob.height, label + suffix))
    return pieces


# -- loading ----------------------------------------------------------------------------------


def _interval(node: Node) -> tuple[float, float]:
    if not isinstance(node.value, list) or len(node.value) != 2:
        raise node.expected("an interval [min, max]")
    lo, hi = (n.as_float() for n in node.as_list())
    if hi <= lo:
        raise node.error(f"expected max > min, got [{lo:g}, {hi:g}]")
    return lo, hi


def _pose(node: Node) -> Pose2D:
    keys = node.as_mapping(("x", "y", "yaw"), required=("x", "y"))
    yaw = keys["yaw"].as_float() if "yaw" in keys else 0.0
    return Pose2D(keys["x"].as_float(), keys["y"].as_float(), yaw)


def _height(keys: dict[str, Node]) -> float:
    return keys["height"].as_float(positive=True) if "height" in keys else DEFAULT_HEIGHT


def _name(keys: dict[str, Node]) -> str:
    return keys["name"].as_str() if "name" in keys else ""


def _wall(node: Node) -> Wall:
    keys = node.as_mapping(("points", "thickness", "height", "closed"), required=("points",))
    points = tuple(p.as_point() for p in keys["points"].as_list(min_length=2))
    closed = keys["closed"].as_bool() if "closed" in keys else False
    for k, (a, b) in enumerate(zip(points, points[1:] + ((points[0],) if closed else ()), strict=False)):
        if a == b:
            raise keys["points"].error(f"segment {k} has zero length (repeated point {list(a)})")
    thickness = keys["thickness"].as_float(positive=True) if "thickness" in keys else DEFAULT_WALL_THICKNESS
    return Wall(points, thickness, _height(keys), closed)


_OBSTACLE_KEYS = {
    "box": ("type", "center", "size", "yaw", "height", "name"),
    "cylinder": ("type", "center", "radius", "height", "name"),
    "polygon": ("type", "vertices", "height", "name"),
}


def _obstacle(node: Node) -> Obstacle:
    if not isinstance(node.value, dict):
        raise node.expected("a mapping with a 'type' key")
    if "type" not in node.value:
        raise node.error(f"missing required key 'type' (one of {', '.join(_OBSTACLE_KEYS)})")
    kind = Node(node.value["type"], node.source, f"{node.path}.type").as_str(tuple(_OBSTACLE_KEYS))
    required = {"box": ("center", "size"), "cylinder": ("center", "radius"), "polygon": ("vertices",)}[kind]
    keys = node.as_mapping(_OBSTACLE_KEYS[kind], required=required)
    if kind == "box":
        size_node = keys["size"]
        if not isinstance(size_node.value, list) or len(size_node.value) != 2:
            raise size_node.expected("a size [sx, sy]")
        size = tuple(n.as_float(positive=True) for n in size_node.as_list())
        yaw = keys["yaw"].as_float() if "yaw" in keys else 0.0
        return Box(keys["center"].as_point(), size, yaw, _height(keys), _name(keys))  # type: ignore[arg-type]
    if kind == "cylinder":
        radius = keys["radius"].as_float(positive=True)
        return Cylinder(keys["center"].as_point(), radius, _height(keys), _name(keys))
    vertices = tuple(p.as_point() for p in keys["vertices"].as_list(min_length=3))
    problem = simple_polygon_problem(np.array(vertices))
    if problem:
        raise keys["vertices"].error(f"not a simple polygon: {problem}")
    return Polygon(vertices, _height(keys), _name(keys))


def _door(node: Node) -> Door:
    keys = node.as_mapping(("name", "points", "thickness", "height"), required=("name", "points"))
    points = tuple(p.as_point() for p in keys["points"].as_list(min_length=2))
    if len(points) != 2:
        raise keys["points"].expected("two points [[x, y], [x, y]]")
    if points[0] == points[1]:
        raise keys["points"].error("the door's two points are the same")
    thickness = keys["thickness"].as_float(positive=True) if "thickness" in keys else 0.05
    return Door(keys["name"].as_str(), points, thickness, _height(keys))  # type: ignore[arg-type]


def _check_inside_bounds(node: Node, bounds: Bounds, x0: float, y0: float, x1: float, y1: float) -> None:
    tol = 1e-9
    if x0 < bounds.xmin - tol or y0 < bounds.ymin - tol or x1 > bounds.xmax + tol or y1 > bounds.ymax + tol:
        raise node.error(
            f"extends to x [{x0:g}, {x1:g}], y [{y0:g}, {y1:g}], outside the bounds "
            f"x [{bounds.xmin:g}, {bounds.xmax:g}], y [{bounds.ymin:g}, {bounds.ymax:g}]"
        )


def _check_free(node: Node, world: WorldSpec, x: float, y: float, what: str) -> None:
    if not world.bounds.contains(x, y):
        raise node.error(f"{what} ({x:g}, {y:g}) lies outside the world bounds")
    piece = world.piece_at(x, y)
    if piece is not None:
        raise node.error(f"{what} ({x:g}, {y:g}) lies inside {piece.label}")


def parse_world(root: Node, default_name: str = "world") -> WorldSpec:
    """Validate a parsed world document."""
    keys = root.as_mapping(
        ("name", "description", "bounds", "walls", "obstacles", "start", "goal", "mapping_route", "doors"),
        required=("bounds", "start", "goal"),
    )
    name = keys["name"].as_str() if "name" in keys else default_name
    description = keys["description"].as_str() if "description" in keys else ""
    bkeys = keys["bounds"].as_mapping(("x", "y"), required=("x", "y"))
    (xmin, xmax), (ymin, ymax) = _interval(bkeys["x"]), _interval(bkeys["y"])
    bounds = Bounds(xmin, ymin, xmax, ymax)

    wall_nodes = keys["walls"].as_list() if "walls" in keys else []
    walls = tuple(_wall(n) for n in wall_nodes)
    for n, wall in zip(wall_nodes, walls, strict=True):
        xs, ys = zip(*wall.points, strict=True)
        _check_inside_bounds(n, bounds, min(xs), min(ys), max(xs), max(ys))
    obstacle_nodes = keys["obstacles"].as_list() if "obstacles" in keys else []
    obstacles = tuple(_obstacle(n) for n in obstacle_nodes)
    door_nodes = keys["doors"].as_list() if "doors" in keys else []
    doors = tuple(_door(n) for n in door_nodes)
    taken = {ob.name for ob in obstacles if ob.name}
    for node, door in zip(door_nodes, doors, strict=True):
        if door.name in taken:
            raise node.error(f"the name {door.name!r} is taken by another obstacle or door")
        taken.add(door.name)

    world = WorldSpec(
        name=name,
        bounds=bounds,
        start=_pose(keys["start"]),
        goal=_pose(keys["goal"]),
        walls=walls,
        obstacles=obstacles,
        mapping_route=tuple(p.as_point() for p in keys["mapping_route"].as_list())
        if "mapping_route" in keys
        else (),
        doors=doors,
        description=description,
        source=root.source,
    )
    for i, node in enumerate(obstacle_nodes):
        label = _label("obstacles", i, obstacles[i].name)
        for piece in world.pieces:
            if piece.label == label or piece.label.startswith(label + " part"):
                _check_inside_bounds(node, bounds, *piece.bounds())
    _check_free(keys["start"], world, world.start.x, world.start.y, "start")
    _check_free(keys["goal"], world, world.goal.x, world.goal.y, "goal")
    if "mapping_route" in keys:
        for node, (x, y) in zip(keys["mapping_route"].as_list(), world.mapping_route, strict=True):
            _check_free(node, world, x, y, "waypoint")
    for node, door in zip(door_nodes, doors, strict=True):
        closed = world.with_obstacles((door.panel(),))
        _check_inside_bounds(node, bounds, *closed.pieces[-1].bounds())
        for what, pose in (("start", world.start), ("goal", world.goal)):
            if closed.piece_at(pose.x, pose.y) is not None:
                raise node.error(f"the closed door would cover the {what}")
    return world


def load_world(path: str | Path) -> WorldSpec:
    """Load and validate a world file.

    Raises:
        InputFileError: the file is missing, not YAML, or breaks the schema (the message names the
            file, the key path and what was expected).
    """
    path = Path(path)
    return parse_world(load_yaml(path), default_name=path.stem)


def available_worlds() -> list[str]:
    """Names of the worlds shipped in ``worlds/``."""
    from tnapf_sim.resources import data_dir

    return sorted(p.stem for p in data_dir("worlds").glob("*.yaml"))


#: generated-world name -> its world file; set by tnapf_sim.world.generate, which the package imports
generated_world_file: Callable[[str], Path] | None = None


def resolve_world(name_or_path: str | Path) -> Path:
    """Path of a shipped world given by name (``corridor``), of a generated one (``barn:17``,
    ``rooms:3?door_width=1.0``: written once to the world cache) or of a world file by path."""
    text = str(name_or_path)
    candidate = Path(text)
    if generated_shape(text) and generated_world_file is not None:
        return generated_world_file(text)
    if names_world_file(text):
        if not candidate.is_file():
            raise InputFileError(f"{candidate}: world file not found")
        return candidate
    from tnapf_sim.resources import data_dir

    path = data_dir("worlds") / f"{text}.yaml"
    if not path.is_file():
        names = available_worlds()
        raise InputFileError(
            f"unknown world {text!r} (shipped: {', '.join(names)}; generated: barn:SEED, rooms:SEED, "
            f"clutter:SEED){suggest(text, names)}"
        )
    return path

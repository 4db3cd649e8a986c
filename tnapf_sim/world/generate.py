"""Generated worlds, named ``FAMILY:SEED`` or ``FAMILY:SEED?key=value&key=value``.

Three families (:mod:`tnapf_sim.world.families`): ``barn`` (BARN's cellular automaton of
cylinders), ``rooms`` (rooms and a corridor joined by doorways) and ``clutter`` (a hall of boxes
and pillars). A world is determined by its family, parameters and seed: draw ``k`` (0, 1, ...) of
seed ``s`` comes from ``numpy.random.default_rng([family code, s, k])``, and the first draw that
passes the checks is the world (at most :data:`MAX_DRAWS` draws). The checks are those the shipped
worlds pass (``tests/world/test_raster.py``): the world loads under the schema's rules, start and
goal are joined on the exact 0.05 m raster for the robot grown by its radius, and by its padded
footprint's inscribed radius too (what the planners need), and the mapping route, found here
along the widest way from start to goal, keeps :data:`ROUTE_CLEARANCE` from every solid on each
straight leg. :mod:`tnapf_sim.world.world_files` writes a world as a world file that ``load_world``
reads back equal, and keeps the generated worlds that are named anywhere.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy import ndimage

from tnapf_sim.defaults import INFLATION_RADIUS, KOBUKI_RADIUS
from tnapf_sim.errors import ConfigError, suggest
from tnapf_sim.grid.moves import is_reachable
from tnapf_sim.world.difficulty import shortest_path
from tnapf_sim.world.families import build_barn, build_clutter, build_rooms, check_clutter, check_rooms
from tnapf_sim.world.geometry import DiscPiece
from tnapf_sim.world.raster import rasterize
from tnapf_sim.world.spec import WorldSpec

#: Draws tried per seed before giving up (each draw is checked; see the module docstring).
MAX_DRAWS = 200
#: Clearance (m) from the robot's centre to any solid along every mapping-route leg, as the
#: shipped worlds keep.
ROUTE_CLEARANCE = 0.3
#: Cells of the route search keep this much more than ROUTE_CLEARANCE at their centres, so the
#: straight step between two neighbouring cells keeps ROUTE_CLEARANCE too.
_ROUTE_MARGIN = 0.005
_CHECK_RESOLUTION = 0.05
_LEG_STEP = 0.01
_CHUNK = 1024


@dataclass(frozen=True)
class Param:
    """One parameter of a family: its type, default, bounds and meaning."""

    kind: type
    default: Any
    low: float
    high: float
    doc: str


@dataclass(frozen=True)
class Family:
    name: str
    summary: str
    build: Callable[[dict, np.random.Generator], WorldSpec]
    params: dict[str, Param]
    #: what the parameters must satisfy together (each within its bounds is not enough): the
    #: first rule broken, said in one line, or None
    check: Callable[[dict], str | None] = lambda values: None


_H = "height (m) of the walls and obstacles"
FAMILIES: dict[str, Family] = {
    "barn": Family(
        "barn",
        "BARN's cellular automaton: a channel of 0.15 m cylinders between two lead-in strips",
        build_barn,
        {
            "fill": Param(float, 0.2, 0.0, 0.6, "initial share of filled cells (BARN: 0.15-0.30)"),
            "smooth_iter": Param(int, 4, 0, 20, "smoothing rounds of the automaton (BARN: 2-4)"),
            "rows": Param(
                int, 30, 8, 200, "cells across the channel, the first and last being walls (BARN: 30)"
            ),
            "cols": Param(int, 30, 4, 200, "cells along the channel (BARN: 30)"),
            "diameter": Param(float, 0.15, 0.02, 1.0, "cylinder diameter and cell pitch in m (BARN: 0.15)"),
            "lead": Param(float, 1.0, 0.8, 10.0, "length (m) of the free strip before and after the field"),
            "height": Param(float, 0.5, 0.05, 5.0, _H),
        },
    ),
    "rooms": Family(
        "rooms",
        "rooms on both sides of a corridor, each with a doorway onto it, some joined to the next",
        build_rooms,
        {
            "width": Param(float, 8.0, 3.0, 40.0, "building length along x (m)"),
            "height": Param(float, 6.0, 3.0, 40.0, "building depth along y (m)"),
            "rooms_per_side": Param(int, 3, 1, 10, "rooms on each side of the corridor"),
            "corridor_width": Param(float, 1.2, 0.7, 5.0, "corridor width (m)"),
            "door_width": Param(float, 0.9, 0.6, 3.0, "doorway width (m)"),
            "min_room_width": Param(float, 1.5, 1.0, 10.0, "narrowest room (m)"),
            "connect": Param(float, 0.5, 0.0, 1.0, "chance that two neighbouring rooms share a doorway"),
            "wall_thickness": Param(float, 0.1, 0.02, 0.5, "wall thickness (m)"),
            "wall_height": Param(float, 1.0, 0.05, 5.0, "wall height (m)"),
        },
        check_rooms,
    ),
    "clutter": Family(
        "clutter",
        "a walled hall of boxes and pillars of several sizes",
        build_clutter,
        {
            "width": Param(float, 6.0, 2.0, 40.0, "hall length along x (m)"),
            "height": Param(float, 5.0, 2.0, 40.0, "hall depth along y (m)"),
            "boxes": Param(int, 8, 0, 200, "boxes to place"),
            "pillars": Param(int, 8, 0, 200, "pillars to place"),
            "box_min": Param(float, 0.2, 0.05, 3.0, "smallest box side (m)"),
            "box_max": Param(float, 0.8, 0.05, 3.0, "largest box side (m)"),
            "pillar_min": Param(float, 0.05, 0.02, 1.5, "smallest pillar radius (m)"),
            "pillar_max": Param(float, 0.25, 0.02, 1.5, "largest pillar radius (m)"),
            "wall_thickness": Param(float, 0.1, 0.02, 0.5, "wall thickness (m)"),
            "wall_height": Param(float, 1.0, 0.05, 5.0, "wall height (m)"),
            "obstacle_height": Param(float, 0.5, 0.05, 5.0, "height (m) of the boxes and pillars"),
        },
        check_clutter,
    ),
}


@dataclass(frozen=True)
class WorldName:
    """A parsed generated-world name: family, seed and the parameters given (checked)."""

    family: str
    seed: int
    params: tuple[tuple[str, Any], ...] = ()

    @property
    def values(self) -> dict[str, Any]:
        """Every parameter of the family: the defaults with the given ones over them."""
        defaults = {k: p.default for k, p in FAMILIES[self.family].params.items()}
        return {**defaults, **dict(self.params)}

    def __str__(self) -> str:
        query = "&".join(f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}" for k, v in self.params)
        return f"{self.family}:{self.seed}" + (f"?{query}" if query else "")


def is_generated(text: str) -> bool:
    """Whether ``text`` has the shape of a generated world's name (``word:...``, no folder)."""
    head, sep, _ = str(text).partition(":")
    return bool(sep) and head.isidentifier() and "/" not in head


def _value(family: str, key: str, raw: Any) -> Any:
    spec = FAMILIES[family].params[key]
    where = f"world {family}: parameter {key!r}"
    try:
        value = spec.kind(raw) if not isinstance(raw, str) or spec.kind is not int else int(raw, 10)
    except (TypeError, ValueError):
        raise ConfigError(
            f"{where} must be {'an integer' if spec.kind is int else 'a number'}, got {raw!r}"
        ) from None
    if isinstance(raw, bool) or (spec.kind is float and not math.isfinite(value)):
        raise ConfigError(f"{where} must be a finite number, got {raw!r}")
    if spec.kind is int and not isinstance(raw, str) and float(raw) != int(raw):
        raise ConfigError(f"{where} must be an integer, got {raw!r}")
    if not spec.low <= value <= spec.high:
        raise ConfigError(f"{where} must lie in [{spec.low:g}, {spec.high:g}], got {value!r}")
    return value


def make_name(family: str, seed: int, params: dict[str, Any] | None = None) -> WorldName:
    """A checked :class:`WorldName`; parameters equal to their default are dropped (one name per world).

    Raises:
        ConfigError: unknown family or parameter (with the closest), or a bad value.
    """
    if family not in FAMILIES:
        raise ConfigError(
            f"unknown world family {family!r} (families: {', '.join(FAMILIES)}){suggest(family, FAMILIES)}"
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"world {family}: the seed must be a non-negative integer, got {seed!r}")
    spec = FAMILIES[family].params
    checked = {}
    for key, raw in (params or {}).items():
        if key not in spec:
            raise ConfigError(
                f"world {family}: unknown parameter {key!r} (parameters: {', '.join(spec)})"
                + suggest(key, spec)
            )
        checked[key] = _value(family, key, raw)
    pairs = tuple(sorted((k, v) for k, v in checked.items() if v != spec[k].default))
    name = WorldName(family, int(seed), pairs)
    broken = FAMILIES[family].check(name.values)
    if broken:
        raise ConfigError(f"world {family}: {broken}")
    return name


def parse_name(text: str) -> WorldName:
    """``barn:17`` or ``barn:17?fill=0.25&smooth_iter=3`` as a checked :class:`WorldName`.

    Raises:
        ConfigError: one line naming what is wrong (family, seed or parameter) and what was expected.
    """
    family, _, rest = str(text).strip().partition(":")
    seed_text, _, query = rest.partition("?")
    if family not in FAMILIES:
        make_name(family, 0)  # raises with the families and the closest
    try:
        seed = int(seed_text, 10)
    except ValueError:
        raise ConfigError(
            f"world {text!r}: expected {family}:SEED with SEED a non-negative integer"
        ) from None
    params: dict[str, Any] = {}
    for item in filter(None, query.split("&")):
        key, eq, value = item.partition("=")
        if not eq:
            raise ConfigError(f"world {text!r}: parameter {item!r} should be KEY=VALUE")
        params[key.strip()] = value.strip()
    return make_name(family, seed, params)


#: The most worlds one seed list may name (a typo's 0-1000000 is refused, not drawn for hours).
MAX_SEEDS = 100_000


def parse_seeds(text: str) -> list[int]:
    """``0-299``, ``5`` or ``0-9,20,30-31`` as the list of seeds (in order, no repeats).

    Raises:
        ConfigError: anything else.
    """
    seeds: dict[int, None] = {}  # ordered, and each seed once
    for part in str(text).split(","):
        lo, dash, hi = part.strip().partition("-")
        try:
            a, b = int(lo, 10), int(hi, 10) if dash else int(lo, 10)
        except ValueError:
            raise ConfigError(f"seeds {text!r}: expected N, N-M or a comma-separated list of them") from None
        if a < 0 or b < a:
            raise ConfigError(f"seeds {text!r}: expected 0 <= N <= M in N-M, got {part.strip()!r}")
        if len(seeds) + b - a + 1 > MAX_SEEDS:
            raise ConfigError(f"seeds {text!r}: more than {MAX_SEEDS} worlds; name fewer at a time")
        seeds.update(dict.fromkeys(range(a, b + 1)))
    return list(seeds)


# -- drawing and checking -------------------------------------------------------------------------


class Clearances:
    """``world.clearance`` of many points at once: the same exact distances, computed for all
    points against all pieces of one shape together instead of point by point."""

    def __init__(self, world: WorldSpec) -> None:
        discs = [p for p in world.pieces if isinstance(p, DiscPiece)]
        self._centres = np.array([d.center for d in discs], dtype=float).reshape(-1, 2)
        self._radii = np.array([d.radius for d in discs], dtype=float)
        groups: dict[int, list[np.ndarray]] = {}
        for piece in world.pieces:
            if not isinstance(piece, DiscPiece):
                groups.setdefault(len(piece.vertices), []).append(piece.vertices)
        # per vertex count: vertices (P, V, 2), edges, squared edge lengths
        self._convex = []
        for stack in groups.values():
            v = np.array(stack)
            e = np.roll(v, -1, axis=1) - v
            self._convex.append((v, e, np.einsum("pvi,pvi->pv", e, e)))

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        best = np.full(len(xy), np.inf)
        for lo in range(0, len(xy), _CHUNK):  # bounded memory: a chunk of points at a time
            part = xy[lo : lo + _CHUNK]
            out = best[lo : lo + _CHUNK]
            if len(self._radii):
                gap = np.hypot(part[:, None, 0] - self._centres[:, 0], part[:, None, 1] - self._centres[:, 1])
                out[:] = np.minimum(out, np.maximum((gap - self._radii).min(axis=1), 0.0))
            for v, e, ee in self._convex:
                d = part[:, None, None, :] - v[None]  # (N, P, V, 2)
                inside = np.all(e[None, ..., 0] * d[..., 1] - e[None, ..., 1] * d[..., 0] >= 0.0, axis=2)
                t = np.clip(np.einsum("npvi,pvi->npv", d, e) / ee, 0.0, 1.0)
                off = d - t[..., None] * e[None]
                dist = np.hypot(off[..., 0], off[..., 1]).min(axis=2)
                out[:] = np.minimum(out, np.where(inside, 0.0, dist).min(axis=1))
        return best


def _clear_leg(clear: Clearances, a: tuple[float, float], b: tuple[float, float]) -> bool:
    n = max(2, math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / _LEG_STEP) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    points = np.asarray(a) + t * (np.asarray(b) - np.asarray(a))
    return bool(clear(points).min() >= ROUTE_CLEARANCE - 1e-9)


def mapping_route(world: WorldSpec) -> tuple[tuple[float, float], ...] | None:
    """Waypoints from start to goal whose straight legs keep ROUTE_CLEARANCE from every solid:
    the shortest way through cells with that clearance (exact, at their centres), cut to as few
    legs as line of sight allows. None when there is no such way."""
    grid = rasterize(world, _CHECK_RESOLUTION)
    clear = Clearances(world)
    # A cell's distance to the nearest occupied cell's centre is within half a cell's diagonal
    # of its true clearance, so only the cells near the threshold need the exact distance.
    approx = ndimage.distance_transform_edt(~grid.occupied) * grid.resolution
    slack = grid.resolution * math.sqrt(0.5) + 1e-9
    threshold = ROUTE_CLEARANCE + _ROUTE_MARGIN
    blocked = approx < threshold
    near = np.argwhere(np.abs(approx - threshold) <= slack)
    if len(near):
        blocked[near[:, 0], near[:, 1]] = clear(grid.cells_to_world(near)) < threshold
    start = grid.world_to_cell(world.start.x, world.start.y)
    goal = grid.world_to_cell(world.goal.x, world.goal.y)
    points = [(world.start.x, world.start.y)]
    if blocked[start] or blocked[goal] or not _clear_leg(clear, points[0], grid.cell_to_world(*start)):
        return None
    cells = shortest_path(blocked, start, goal)
    if cells is None:
        return None
    path = [grid.cell_to_world(r, c) for r, c in cells] + [(world.goal.x, world.goal.y)]
    at = 0
    for _ in range(len(path)):  # bounded: every pass moves at least one point on
        if at == len(path) - 1:
            break
        if not _clear_leg(clear, path[at], path[at + 1]):
            return None
        nxt = at + 1
        while nxt + 1 < len(path) and _clear_leg(clear, path[at], path[nxt + 1]):
            nxt += 1
        points.append(path[nxt])
        at = nxt
    return tuple((round(x, 6), round(y, 6)) for x, y in points)


def check_problem(world: WorldSpec) -> str | None:
    """Why ``world`` fails the shipped worlds' checks, or None when it passes them."""
    truth = rasterize(world, _CHECK_RESOLUTION)
    for radius, what in ((KOBUKI_RADIUS, "the robot"), (INFLATION_RADIUS, "the robot's padded footprint")):
        grown = truth.inflate(radius).blocked()
        start = truth.world_to_cell(world.start.x, world.start.y)
        goal = truth.world_to_cell(world.goal.x, world.goal.y)
        if not is_reachable(grown, start, goal):
            return f"start and goal are not joined for {what}"
        if radius == KOBUKI_RADIUS:
            cells = [truth.world_to_cell(x, y) for x, y in world.mapping_route]
            if not all(is_reachable(grown, a, b) for a, b in zip(cells, cells[1:], strict=False)):
                return "a mapping-route leg is not joined for the robot"
    points = [(world.start.x, world.start.y), *world.mapping_route]
    clear = Clearances(world)
    if len(points) < 2 or not all(_clear_leg(clear, a, b) for a, b in zip(points, points[1:], strict=False)):
        return f"no mapping route keeps {ROUTE_CLEARANCE} m clear"
    return None


@dataclass(frozen=True)
class Generated:
    """A generated world, the draw that gave it (0 = the first) and why the earlier ones failed."""

    world: WorldSpec
    name: WorldName
    draws: int
    rejected: tuple[str, ...] = ()


def generate(name: WorldName | str) -> Generated:
    """The world of ``name``: the first of its draws that passes the checks.

    Raises:
        ConfigError: a bad name, or no draw of MAX_DRAWS passed (the message says why the last failed).
    """
    wname = parse_name(name) if isinstance(name, str) else name
    family = FAMILIES[wname.family]
    code = zlib.crc32(wname.family.encode())
    values = wname.values
    rejected: list[str] = []
    for draw in range(MAX_DRAWS):
        rng = np.random.default_rng([code, wname.seed, draw])
        world = family.build(values, rng)
        problem = None
        route = mapping_route(world)
        if route is None:
            problem = f"no mapping route keeps {ROUTE_CLEARANCE} m clear"
        else:
            description = f"{family.summary}; generated as {wname} (draw {draw}) from " + ", ".join(
                f"{k}={v!r}" for k, v in values.items()
            )
            world = replace(world, name=str(wname), mapping_route=route, description=description)
            problem = check_problem(world)
        if problem is None:
            return Generated(world, wname, draw, tuple(rejected))
        rejected.append(problem)
    raise ConfigError(
        f"world {wname}: none of {MAX_DRAWS} draws passed the checks (the last: {rejected[-1]})"
    )

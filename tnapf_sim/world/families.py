"""The three families of generated worlds, each one draw from a seeded generator.

``barn``: the BARN benchmark's cellular automaton (Perille et al., "Benchmarking Metric Ground
Navigation", 2020): a grid of cylinders one diameter apart, every inner cell filled with
probability ``fill``, then ``smooth_iter`` rounds of the rule "a cell with 5 or more filled
neighbours (of 8) fills, one with 1 or fewer empties, any other keeps its state", computed from
the previous round as a whole. The first and last rows are filled and stay filled (cells beyond
them count as filled neighbours), so the field is a channel; here those two rows are the side
walls, and a lead-in strip before and after the field holds the start and the goal.
``rooms``: a building of rooms on both sides of a corridor, each room opening onto it through a
doorway, some rooms also joined to their neighbour.
``clutter``: a hall of boxes (random size and yaw) and pillars (random radius).

A builder returns the world without its mapping route; :mod:`tnapf_sim.world.generate` adds the
route and applies the checks (and redraws when a draw fails them).
"""

from __future__ import annotations

import math

import numpy as np

from tnapf_sim.types import Pose2D
from tnapf_sim.world.spec import Bounds, Box, Cylinder, Door, Wall, WorldSpec

#: The automaton's thresholds (BARN's): fill at this many filled neighbours or more ...
FILL_AT = 5
#: ... and empty at this many or fewer.
EMPTY_AT = 1
#: Margin (m) kept free round the start and goal when placing clutter.
ENDPOINT_CLEARANCE = 0.6


def smooth(cells: np.ndarray) -> np.ndarray:
    """One round of BARN's rule on a boolean grid, every cell from the previous round's counts;
    rows beyond the first and last count as filled (their corners too, as BARN counts them),
    columns beyond the ends as empty, and the first and last rows stay filled."""
    rows, cols = cells.shape
    padded = np.pad(cells, ((0, 0), (1, 1)), constant_values=False)
    padded = np.pad(padded, ((1, 1), (0, 0)), constant_values=True).astype(np.int8)  # corners too
    neighbours = sum(
        padded[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
        for dr in (-1, 0, 1)
        for dc in (-1, 0, 1)
        if (dr, dc) != (0, 0)
    )
    out = np.where(neighbours >= FILL_AT, True, np.where(neighbours <= EMPTY_AT, False, cells))
    out[0, :] = out[-1, :] = True
    return out


def cellular_automaton(
    rows: int, cols: int, fill: float, smooth_iter: int, rng: np.random.Generator
) -> np.ndarray:
    """BARN's automaton: a boolean ``(rows, cols)`` array, True where a cylinder stands."""
    cells = rng.random((rows, cols)) < fill
    cells[0, :] = cells[-1, :] = True
    for _ in range(smooth_iter):
        cells = smooth(cells)
    return cells


def _outer_wall(width: float, height: float, thickness: float, wall_height: float) -> Wall:
    h = thickness / 2.0
    corners = ((h, h), (width - h, h), (width - h, height - h), (h, height - h))
    return Wall(corners, thickness, wall_height, closed=True)


#: The least distance (m) from a BARN world's start and goal to the side walls' faces. The rows
#: next but one to a wall were 0.225 m from it (always redrawn, since the mapping route needs
#: 0.3 m); those two further in 0.375 m, where a built map one cell off can put the goal inside
#: the robot's inscribed radius on the 0.1 m costmap. With the 0.15 m pitch: 0.525 m.
SIDE_CLEARANCE_M = 0.4


def build_barn(p: dict, rng: np.random.Generator) -> WorldSpec:
    """A BARN field between two lead-in strips, walls round it all (see the module docstring)."""
    rows, cols, pitch, lead = p["rows"], p["cols"], p["diameter"], p["lead"]
    cells = cellular_automaton(rows, cols, p["fill"], p["smooth_iter"], rng)
    width, height = cols * pitch + 2 * lead, rows * pitch
    # the automaton's first and last rows are the side walls, one pitch thick like the row itself
    walls = (_outer_wall(width, height, pitch, p["height"]),)
    inner = np.argwhere(cells[1:-1, :]) + (1, 0)
    obstacles = tuple(
        Cylinder((lead + (c + 0.5) * pitch, (r + 0.5) * pitch), pitch / 2.0, p["height"]) for r, c in inner
    )
    # start and goal on rows of the channel drawn at random, as BARN draws them on its open ends,
    # whose centres keep SIDE_CLEARANCE_M from the side walls' faces (the middle row of a channel
    # too narrow for that)
    lo = math.ceil(SIDE_CLEARANCE_M / pitch + 0.5 - 1e-9)
    hi = rows - lo
    if hi <= lo:
        lo, hi = rows // 2, rows // 2 + 1
    y_start, y_goal = ((rng.integers(lo, hi) + 0.5) * pitch for _ in range(2))
    # each in the middle of its strip's free length, between the end wall's face (one pitch in)
    # and the field: 0.425 m from both with the defaults. At the strip's middle (0.35 m from the
    # wall) a built map's wall drawn one 0.05 m cell nearer put the goal inside the robot's
    # inscribed radius on the 0.1 m costmap, and no planner could reach it (barn:7151)
    x_in = (pitch + lead) / 2.0
    start = Pose2D(x_in, float(y_start), 0.0)
    goal = Pose2D(width - x_in, float(y_goal), 0.0)
    return WorldSpec("barn", Bounds(0.0, 0.0, width, height), start, goal, walls, obstacles)


def _split(length: float, count: int, minimum: float, rng: np.random.Generator) -> list[float]:
    """``count`` widths summing to ``length``, each at least ``minimum``, drawn at random."""
    spare = length - count * minimum
    shares = rng.dirichlet(np.ones(count))
    return [minimum + spare * float(s) for s in shares]


def _wall_with_gaps(
    a: tuple[float, float], b: tuple[float, float], gaps: list[tuple[float, float]], t: float, h: float
) -> list[Wall]:
    """Segments of the straight wall ``a``-``b`` with the gaps (distances along it) left open.
    A wall segment reaches half its thickness beyond its points, so the points stop that much
    short of each gap: a gap is as wide as it says."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    at, out = 0.0, []
    for g0, g1 in sorted(gaps) + [(length + t / 2.0, length)]:
        end = g0 - t / 2.0
        if end - at > 1e-9:
            out.append(Wall(((a[0] + ux * at, a[1] + uy * at), (a[0] + ux * end, a[1] + uy * end)), t, h))
        at = g1 + t / 2.0
    return out


def build_rooms(p: dict, rng: np.random.Generator) -> WorldSpec:
    """Rooms above and below a corridor along x, each with a doorway onto it."""
    width, height, t, h = p["width"], p["height"], p["wall_thickness"], p["wall_height"]
    corridor, door = p["corridor_width"], p["door_width"]
    n = p["rooms_per_side"]
    walls: list[Wall] = [_outer_wall(width, height, t, h)]
    doors: list[Door] = []
    y0 = (height - corridor) / 2.0  # corridor's lower wall
    y1 = y0 + corridor
    rooms: list[tuple[float, float, float, float]] = []  # x0, x1, y_low, y_high of each room
    for side, (ylo, yhi, wall_y) in enumerate(((t, y0, y0), (y1, height - t, y1))):
        widths = _split(width - 2 * t, n, p["min_room_width"], rng)
        edges = np.concatenate([[t], t + np.cumsum(widths)])
        gaps = []
        for k in range(n):
            x0, x1 = float(edges[k]), float(edges[k + 1])
            rooms.append((x0, x1, ylo, yhi))
            # a doorway onto the corridor somewhere along the room's side
            lo, hi = x0 + t + 0.1, x1 - t - 0.1 - door
            d0 = float(rng.uniform(lo, hi)) if hi > lo else (x0 + x1 - door) / 2.0
            gaps.append((d0, d0 + door))
            doors.append(Door(f"door_{side}_{k}", ((d0, wall_y), (d0 + door, wall_y))))
        walls += _wall_with_gaps(
            (t / 2.0, wall_y),
            (width - t / 2.0, wall_y),
            [(g0 - t / 2.0, g1 - t / 2.0) for g0, g1 in gaps],
            t,
            h,
        )
        for k in range(1, n):
            x = float(edges[k])
            inner_gaps = []
            if rng.random() < p["connect"]:
                # a doorway between neighbouring rooms, away from the corridor wall and the outer one
                span = yhi - ylo
                d0 = float(rng.uniform(0.2, max(0.2, span - door - 0.2)))
                inner_gaps.append((d0, d0 + door))  # along the wall from ylo
                lo_y = ylo + d0
                doors.append(Door(f"door_{side}_{k - 1}_{k}", ((x, lo_y), (x, lo_y + door))))
            walls += _wall_with_gaps((x, ylo), (x, yhi), inner_gaps, t, h)
    a, b = rng.choice(len(rooms), size=2, replace=False)
    if rooms[a][2] == rooms[b][2] and n > 1:  # prefer rooms across the corridor: a longer way
        b = int(rng.integers(n, 2 * n)) if a < n else int(rng.integers(0, n))
    (ax0, ax1, ay0, ay1), (bx0, bx1, by0, by1) = rooms[a], rooms[b]
    start = Pose2D((ax0 + ax1) / 2.0, (ay0 + ay1) / 2.0, 0.0)
    goal = Pose2D((bx0 + bx1) / 2.0, (by0 + by1) / 2.0, 0.0)
    return WorldSpec(
        "rooms", Bounds(0.0, 0.0, width, height), start, goal, tuple(walls), (), (), tuple(doors)
    )


def build_clutter(p: dict, rng: np.random.Generator) -> WorldSpec:
    """A walled hall with ``boxes`` boxes and ``pillars`` pillars placed at random."""
    width, height, t, h = p["width"], p["height"], p["wall_thickness"], p["wall_height"]
    walls = (_outer_wall(width, height, t, h),)
    start = Pose2D(0.6, float(rng.uniform(0.6, height - 0.6)), 0.0)
    goal = Pose2D(width - 0.6, float(rng.uniform(0.6, height - 0.6)), 0.0)
    obstacles: list[Box | Cylinder] = []
    lo_size, hi_size = p["box_min"], p["box_max"]
    lo_r, hi_r = p["pillar_min"], p["pillar_max"]
    wanted = [("box", k) for k in range(p["boxes"])] + [("pillar", k) for k in range(p["pillars"])]
    for kind, _ in wanted:
        for _ in range(50):  # bounded: a crowded hall simply gets fewer obstacles
            if kind == "box":
                size = (float(rng.uniform(lo_size, hi_size)), float(rng.uniform(lo_size, hi_size)))
                yaw = float(rng.uniform(0.0, math.pi))
                reach = math.hypot(*size) / 2.0
            else:
                radius = float(rng.uniform(lo_r, hi_r))
                reach = radius
            cx = float(rng.uniform(t + reach, width - t - reach))
            cy = float(rng.uniform(t + reach, height - t - reach))
            near = min(math.hypot(cx - q.x, cy - q.y) for q in (start, goal))
            if near < reach + ENDPOINT_CLEARANCE:
                continue
            if kind == "box":
                obstacles.append(Box((cx, cy), size, yaw, p["obstacle_height"]))  # type: ignore[arg-type]
            else:
                obstacles.append(Cylinder((cx, cy), radius, p["obstacle_height"]))
            break
    return WorldSpec("clutter", Bounds(0.0, 0.0, width, height), start, goal, walls, tuple(obstacles))


def check_rooms(v: dict) -> str | None:
    """What rooms' parameters must satisfy together: the first rule broken, or None."""
    inside = v["width"] - 2 * v["wall_thickness"]
    if v["rooms_per_side"] * v["min_room_width"] > inside:
        return (
            f"rooms_per_side {v['rooms_per_side']} x min_room_width {v['min_room_width']:g} m is more "
            f"than the {inside:g} m inside the walls (width {v['width']:g} m)"
        )
    if v["door_width"] + 2 * v["wall_thickness"] > v["min_room_width"]:
        room = v["min_room_width"]
        return f"door_width {v['door_width']:g} m does not fit in a room of min_room_width {room:g} m"
    depth = (v["height"] - v["corridor_width"]) / 2 - v["wall_thickness"]
    # a doorway between neighbouring rooms keeps 0.2 m from either end of their shared wall
    shared = v["connect"] > 0 and v["rooms_per_side"] > 1  # some rooms share a doorway
    if depth < (v["door_width"] + 0.4 if shared else 0.0) - 1e-9 or depth <= 0:
        return (
            f"height {v['height']:g} m leaves rooms {depth:.2f} m deep beside a corridor_width "
            f"{v['corridor_width']:g} m corridor, too shallow for a door_width {v['door_width']:g} m doorway"
        )
    return None


def check_clutter(v: dict) -> str | None:
    """What clutter's parameters must satisfy together: the first rule broken, or None."""
    for kind, count in (("box", v["boxes"]), ("pillar", v["pillars"])):
        if count and v[f"{kind}_min"] > v[f"{kind}_max"]:  # sizes drawn only for what is placed
            return f"{kind}_min {v[f'{kind}_min']:g} is more than {kind}_max {v[f'{kind}_max']:g}"
    inside = min(v["width"], v["height"]) - 2 * v["wall_thickness"]
    reach = max(math.hypot(v["box_max"], v["box_max"]), 2 * v["pillar_max"])
    if reach >= inside:
        return (
            f"an obstacle up to {reach:.2f} m across does not fit in the {inside:g} m inside the hall's walls"
        )
    return None

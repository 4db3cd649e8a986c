"""The registered planners: 8-neighbour A* (and Dijkstra), TNAPF and ROS 1's global_planner."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from tnapf_sim.errors import UnknownOptionError
from tnapf_sim.grid.costmap import FREE_SPACE, LETHAL_OBSTACLE, CostGrid
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.planning._astar_kernel import astar_kernel
from tnapf_sim.planning._astar_kernel import work_bytes as astar_work_bytes
from tnapf_sim.planning._global_planner_kernel import (
    POT_HIGH,
    astar_potentials,
    clear_endpoint,
    dijkstra_potentials,
    gradient_path,
    grid_path,
)
from tnapf_sim.planning._kernel_codes import (
    BOUND_HIT,
    CORNER_CODES,
    COUNTERS,
    FOUND,
    HEURISTICS,
    NO_PATH,
    WHOLE_REGIONS,
)
from tnapf_sim.planning._tnapf_kernel import tnapf_kernel, work_bytes
from tnapf_sim.planning._workspace import buffer
from tnapf_sim.planning.options import (
    Option,
    boolean,
    choice,
    non_negative_int,
    optional_non_negative_int,
    optional_positive_int,
    positive_float,
    positive_int,
)
from tnapf_sim.planning.problem import PlanningProblem
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import NO_LIMIT, PlanResult, kernel_result

_CORNER = Option(
    "forbid",
    choice(*CORNER_CODES),
    "diagonal moves: 'forbid' unless both orthogonal cells are free, 'allow_one' if one is, 'allow'",
)
_DIAGONAL = Option(
    math.sqrt(2.0),
    positive_float,
    "cost of a diagonal step in cells: sqrt(2) as eq. 11; 1 matches grid libraries that count moves",
)
_BOUND = Option(
    None, optional_positive_int, "iteration bound (None: the planner's own, never reached on a finite map)"
)


def _astar(problem, heuristic, corner_cutting, max_expansions, diagonal_cost):
    blocked, start, goal, resolution = problem.blocked, problem.start, problem.goal, problem.resolution
    # taken before the clock starts, so that search_time_s is the compiled search's alone
    work = buffer("astar", astar_work_bytes(*blocked.shape, 0))
    t0 = time.perf_counter()
    status, path, length, evals, expanded, searched = astar_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        HEURISTICS[heuristic],
        CORNER_CODES[corner_cutting],
        NO_LIMIT if max_expansions is None else max_expansions,
        diagonal_cost,
        0,
        work,
    )
    elapsed = time.perf_counter() - t0
    # The goal (or the cell at the bound) is taken from the open list but its neighbours are never
    # costed, so the paper's Figure 4 counts three expansions, 24 nodes, from [3,2] to [3,5].
    costed = expanded - 1 if status in (FOUND, BOUND_HIT) and expanded > 0 else expanded
    return kernel_result(
        status,
        path,
        length,
        evals,
        expanded,
        resolution,
        elapsed,
        {"heuristic": heuristic},
        8 * costed,
        searched,
    )


@register_planner(
    "astar",
    {
        "heuristic": Option(
            "manhattan",
            choice(*HEURISTICS),
            "'manhattan' (eq. 12, the paper's; inadmissible with diagonals), 'octile' (optimal), "
            "'euclidean', 'chebyshev' (optimal only with diagonal_cost 1), 'zero' (Dijkstra)",
        ),
        "corner_cutting": _CORNER,
        "max_expansions": _BOUND,
        "diagonal_cost": _DIAGONAL,
    },
    "8-neighbour A* (eq. 9-12), closed list without reopening",
)
def astar(problem: PlanningProblem, heuristic, corner_cutting, max_expansions, diagonal_cost) -> PlanResult:
    return _astar(problem, heuristic, corner_cutting, max_expansions, diagonal_cost)


@register_planner(
    "dijkstra",
    {"corner_cutting": _CORNER, "max_expansions": _BOUND, "diagonal_cost": _DIAGONAL},
    "8-neighbour Dijkstra (A* with a zero heuristic)",
)
def dijkstra(problem: PlanningProblem, corner_cutting, max_expansions, diagonal_cost) -> PlanResult:
    return _astar(problem, "zero", corner_cutting, max_expansions, diagonal_cost)


@register_planner(
    "tnapf",
    {
        "heuristic": Option("manhattan", choice(*HEURISTICS), "H of the three-neighbour F = G + H (eq. 12)"),
        "corner_cutting": _CORNER,
        "region_radius": Option(
            None,
            optional_non_negative_int,
            "None: whole 8-connected obstacle regions (the paper's); a number: regions grow only inside "
            "a window of that half-width (cells) around the seed",
        ),
        "switch_margin": Option(1, non_negative_int, "width (cells) of the switching area around a region"),
        "local_search": Option(
            "chain",
            choice("chain", "open_list"),
            "'chain': Figure 5's single chain of cells, backing off at dead ends; 'open_list': "
            "an A* open list over the three-neighbour expansions",
        ),
        "line": Option(
            "supercover",
            choice("supercover", "first_hit"),
            "'supercover': every obstacle region the line to the goal passes through (the Intersect "
            "list); 'first_hit': only the first blocked cell of the Bresenham line",
        ),
        "loops": Option(
            "adjacent",
            choice("adjacent", "revisits"),
            "cut the walk's loops wherever it comes back next to a cell it passed ('adjacent') or "
            "only where it steps on one again ('revisits')",
        ),
        "rectangles": Option(True, boolean, "fill each region's bounding rectangle (eq. 7-8)"),
        "potential_field": Option(True, boolean, "attraction steps outside switching areas (eq. 13-14)"),
        "max_iterations": _BOUND,
    },
    "three-neighbour A* with an attraction-only potential field (the paper's planner)",
)
def tnapf(problem: PlanningProblem, **options) -> PlanResult:
    # the registry has checked every option; the exit rule is not one (see tnapf_search)
    return tnapf_search(
        problem.blocked, problem.start, problem.goal, problem.resolution, **options, exit_nearer=True
    )


def tnapf_search(
    blocked,
    start,
    goal,
    resolution,
    heuristic="manhattan",
    corner_cutting="forbid",
    region_radius=None,
    switch_margin=1,
    local_search="chain",
    line="supercover",
    loops="adjacent",
    rectangles=True,
    potential_field=True,
    max_iterations=None,
    exit_nearer=True,
) -> PlanResult:
    """TNAPF on a uint8 mask, with the exit rule open too (``exit_nearer=False`` leaves a local
    search at the first cell outside every switching area, nearer or not). That rule is not a
    planner option because without it the planner need not terminate; this entry point exists so
    that ``scripts/measure_exit_rule.py`` can show how often."""
    # A chain enters each cell at most once per search and comes back to it at most once per
    # neighbour that died (8), looking at up to four groups each time: at most 36 iterations a
    # cell. The open list pops each cell once. A search ends strictly nearer the goal than it
    # began, as does an attraction step: at most cells * (36 cells + 1) iterations in all.
    n = blocked.size
    bound = n * (36 * n + 1) if max_iterations is None else max_iterations
    work = buffer("tnapf", work_bytes(*blocked.shape, local_search == "chain"))  # before the clock
    t0 = time.perf_counter()
    status, path, length, evals, expanded, virtual, switching, counters = tnapf_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        HEURISTICS[heuristic],
        CORNER_CODES[corner_cutting],
        WHOLE_REGIONS if region_radius is None else region_radius,
        switch_margin,
        rectangles,
        potential_field,
        local_search == "chain",
        line == "supercover",
        exit_nearer,
        loops == "adjacent",
        bound,
        work,
    )
    elapsed = time.perf_counter() - t0
    # tolist() gives Python ints in one call: int() of each numpy scalar was a fifth of the
    # Python around a Table 1 query
    details = dict(zip(COUNTERS, counters.tolist(), strict=True))
    details["iteration_bound"] = int(bound)
    details["virtual_obstacles"] = virtual
    details["switching_area"] = switching
    return kernel_result(
        status,
        path,
        length,
        evals,
        expanded,
        resolution,
        elapsed,
        details,
        nodes_paper=details["nodes_paper"],
    )


def _cost_array(grid) -> np.ndarray:
    """The costmap_2d cost values a cost-aware planner reads from whatever :func:`plan` was given."""
    if isinstance(grid, CostGrid):
        return grid.costs
    if isinstance(grid, OccupancyGrid):
        return np.where(grid.blocked(unknown_is_blocked=True), LETHAL_OBSTACLE, FREE_SPACE).astype(np.uint8)
    return np.where(np.asarray(grid) != 0, LETHAL_OBSTACLE, FREE_SPACE).astype(np.uint8)


@register_planner(
    "global_planner",
    {
        "expander": Option(
            "astar",
            choice("astar", "dijkstra"),
            "'astar' (use_dijkstra false: 4-connected, Manhattan distance x neutral cost; the paper's "
            "Table 3 A*) or 'dijkstra' (ROS's default expander, with its precise start)",
        ),
        "potential": Option(
            "quadratic", choice("quadratic", "simple"), "use_quadratic true (default) or false"
        ),
        "path": Option(
            "gradient",
            choice("gradient", "grid"),
            "'gradient' (use_grid_path false: gradient descent, a continuous polyline) or 'grid'",
        ),
        "lethal_cost": Option(253, positive_int, "cells at or above it are not entered (1-255)"),
        "neutral_cost": Option(50, positive_int, "cost of a free step (1-255)"),
        "cost_factor": Option(3.0, positive_float, "Dijkstra expander: cost x factor + neutral"),
        "allow_unknown": Option(True, boolean, "let the search enter unknown (255) cells"),
    },
    "ROS 1 navigation's global_planner on a costmap_2d cost grid (Table 3's A*)",
)
def global_planner(
    problem: PlanningProblem,
    expander,
    potential,
    path,
    lethal_cost,
    neutral_cost,
    cost_factor,
    allow_unknown,
):
    for name, value in (("lethal_cost", lethal_cost), ("neutral_cost", neutral_cost)):
        if value > 255:
            raise UnknownOptionError(f"planner 'global_planner' option {name!r}: expected 1-255, got {value}")
    start, goal, resolution = problem.start, problem.goal, problem.resolution
    inner = _cost_array(problem.costmap)
    h, w = inner.shape
    # A frame of lethal cells, as a costmap that reaches one cell past the map would have: ROS's
    # outline_map (on by default) makes the costmap's border lethal, and the frame is that border,
    # so the map's own edge cells stay usable.
    costs = np.full((h + 2, w + 2), LETHAL_OBSTACLE, np.uint8)
    costs[1:-1, 1:-1] = inner
    ny, nx = costs.shape
    sx, sy = float(start[1] + 1), float(start[0] + 1)
    gx, gy = float(goal[1] + 1), float(goal[0] + 1)
    t0 = time.perf_counter()
    flat = costs.ravel()
    flat[int(sx) + nx * int(sy)] = FREE_SPACE  # clearRobotCell
    field = np.empty(nx * ny, np.float32)
    computed = np.zeros(nx * ny, np.bool_)
    quadratic = potential == "quadratic"
    # both expanders take the grid, the ends, ROS's cycle bound (2 x cells) and the costs first
    common = (flat, nx, ny, sx, sy, gx, gy, 2 * nx * ny, lethal_cost, neutral_cost)
    if expander == "astar":
        found, expanded = astar_potentials(*common, allow_unknown, quadratic, field, computed)
    else:
        found, expanded = dijkstra_potentials(
            *common, np.float32(cost_factor), allow_unknown, quadratic, True, field, computed
        )
    ok = False
    points = np.empty((0, 2))
    stage = "potential"
    if found:
        clear_endpoint(flat, field, nx, ny, int(gx), int(gy), 2, neutral_cost, quadratic, 1)
        if path == "gradient":
            ok, points = gradient_path(field, nx, ny, sx, sy, gx, gy, lethal_cost, 0.5)
        else:
            ok, points = grid_path(field, nx, ny, sx, sy, gx, gy)
        stage = "path" if not ok else ""
    elapsed = time.perf_counter() - t0
    evals = computed.reshape(ny, nx)[1:-1, 1:-1].astype(np.int32)
    details = {
        "expander": expander,
        "potential": potential,
        "path": path,
        "failed_stage": stage,
        "potential_field": np.where(field < POT_HIGH, field, np.inf).reshape(ny, nx)[1:-1, 1:-1],
    }
    if not ok:
        return kernel_result(
            NO_PATH,
            np.empty((0, 2), np.int64),
            np.inf,
            evals,
            expanded,
            resolution,
            elapsed,
            details,
            4 * expanded,
        )
    # ROS traces from the goal to the start, reverses, then appends the goal pose once more; the
    # repeated goal (a zero-length segment) is dropped here. Points are (x, y) = (col, row).
    rc = points[::-1, ::-1] - 1.0
    rc = np.vstack([rc, [[float(goal[0]), float(goal[1])]]])
    keep = np.ones(len(rc), bool)
    keep[1:] = np.any(np.diff(rc, axis=0) != 0, axis=1)
    rc = rc[keep]
    cells = np.rint(rc).astype(np.int64)
    cell_keep = np.ones(len(cells), bool)
    cell_keep[1:] = np.any(np.diff(cells, axis=0) != 0, axis=1)
    length = float(np.sum(np.hypot(*np.diff(rc, axis=0).T)))
    result = kernel_result(
        FOUND, cells[cell_keep], length, evals, expanded, resolution, elapsed, details, 4 * expanded
    )
    return dataclasses.replace(result, polyline=rc)

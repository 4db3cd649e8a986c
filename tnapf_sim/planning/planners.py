"""The registered planners: 8-neighbour A* (and Dijkstra) and TNAPF."""

from __future__ import annotations

import math
import time

import numpy as np

from tnapf_sim.grid.moves import CORNER_CUTTING
from tnapf_sim.planning._astar_kernel import astar_kernel
from tnapf_sim.planning._kernels_common import BOUND_HIT, FOUND, HEURISTICS
from tnapf_sim.planning._tnapf_kernel import COUNTERS, tnapf_kernel
from tnapf_sim.planning.base import (
    Option,
    PlanResult,
    boolean,
    choice,
    non_negative_int,
    optional_positive_int,
    positive_float,
    register_planner,
)

_REASONS = {FOUND: "", BOUND_HIT: "iteration_bound"}
_NO_LIMIT = np.iinfo(np.int64).max

_CORNER = Option(
    "forbid",
    choice(*CORNER_CUTTING),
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


def _result(status, path, length_cells, evals, expanded, resolution, search_time, details=None) -> PlanResult:
    ok = status == FOUND
    return PlanResult(
        success=ok,
        path=path,
        length_m=float(length_cells) * resolution if ok else float("inf"),
        length_cells=float(length_cells) if ok else float("inf"),
        nodes_searched=int(np.count_nonzero(evals)),
        nodes_expanded=int(expanded),
        time_s=0.0,
        planner="",
        reason=_REASONS.get(status, "no_path"),
        search_counts=evals,
        details=details or {},
        search_time_s=search_time,
    )


def _astar(blocked, start, goal, resolution, heuristic, corner_cutting, max_expansions, diagonal_cost):
    t0 = time.perf_counter()
    status, path, length, evals, expanded = astar_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        HEURISTICS[heuristic],
        CORNER_CUTTING[corner_cutting],
        _NO_LIMIT if max_expansions is None else max_expansions,
        diagonal_cost,
    )
    elapsed = time.perf_counter() - t0
    return _result(status, path, length, evals, expanded, resolution, elapsed, {"heuristic": heuristic})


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
def astar(blocked, start, goal, resolution, heuristic, corner_cutting, max_expansions, diagonal_cost):
    return _astar(blocked, start, goal, resolution, heuristic, corner_cutting, max_expansions, diagonal_cost)


@register_planner(
    "dijkstra",
    {"corner_cutting": _CORNER, "max_expansions": _BOUND, "diagonal_cost": _DIAGONAL},
    "8-neighbour Dijkstra (A* with a zero heuristic)",
)
def dijkstra(blocked, start, goal, resolution, corner_cutting, max_expansions, diagonal_cost):
    return _astar(blocked, start, goal, resolution, "zero", corner_cutting, max_expansions, diagonal_cost)


@register_planner(
    "tnapf",
    {
        "heuristic": Option("manhattan", choice(*HEURISTICS), "H of the three-neighbour F = G + H (eq. 12)"),
        "corner_cutting": _CORNER,
        "region_radius": Option(
            3, non_negative_int, "half-width (cells) of the local window an obstacle region grows in"
        ),
        "switch_margin": Option(1, non_negative_int, "width (cells) of the switching area around a region"),
        "rectangles": Option(True, boolean, "fill each region's bounding rectangle (eq. 7-8)"),
        "potential_field": Option(True, boolean, "attraction steps outside switching areas (eq. 13-14)"),
        "gain": Option(
            5.0, positive_float, "attractive gain m1 (eq. 13); scales the force, not its direction"
        ),
        "max_iterations": _BOUND,
    },
    "three-neighbour A* with an attraction-only potential field (the paper's planner)",
)
def tnapf(
    blocked,
    start,
    goal,
    resolution,
    heuristic,
    corner_cutting,
    region_radius,
    switch_margin,
    rectangles,
    potential_field,
    gain,
    max_iterations,
):
    # A local search pops each cell at most once and ends nearer the goal than it began, and an
    # attraction step always gets nearer: at most cells * (cells + 1) iterations in all.
    bound = blocked.size * (blocked.size + 1) if max_iterations is None else max_iterations
    t0 = time.perf_counter()
    status, path, length, evals, expanded, virtual, switching, counters = tnapf_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        HEURISTICS[heuristic],
        CORNER_CUTTING[corner_cutting],
        region_radius,
        switch_margin,
        rectangles,
        potential_field,
        gain,
        bound,
    )
    elapsed = time.perf_counter() - t0
    details = {name: int(v) for name, v in zip(COUNTERS, counters, strict=True)}
    details["iteration_bound"] = int(bound)
    details["fallback_used"] = False
    details["virtual_obstacles"] = virtual.astype(bool)
    details["switching_area"] = switching & (blocked == 0) & (virtual == 0)
    return _result(status, path, length, evals, expanded, resolution, elapsed, details)

"""Any-angle planners: Theta* and Lazy Theta*, registered behind :func:`tnapf_sim.planning.plan`.

Their paths are polylines between cell centres (``PlanResult.polyline``; ``path`` holds the
waypoint cells). Every segment has line of sight under the corner rule (see
``_anyangle_kernel.line_of_sight``), and no path is shorter than the straight line from start to
goal. Neither planner is guaranteed to stay at or below the octile (8-neighbour) optimum. Measured
on the tests' 10,000 generated maps (8,471 with a path): Theta* never exceeds it; Lazy Theta*, which
falls back to the best expanded neighbour when the assumed parent turns out hidden, exceeds it on
22 maps, by at most 17.2 % (short detours on small maps). The tests pin both.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from tnapf_sim.grid.moves import CORNER_CUTTING
from tnapf_sim.planning._anyangle_kernel import theta_star_kernel
from tnapf_sim.planning.base import Option, choice, optional_positive_int, register_planner
from tnapf_sim.planning.planners import _NO_LIMIT, _result

#: How far above the octile optimum a path may be (relative), as measured (see the docstring).
OVER_OPTIMUM = {"theta_star": 1e-9, "lazy_theta_star": 0.172}

_OPTIONS = {
    "corner_cutting": Option(
        "forbid",
        choice(*CORNER_CUTTING),
        "the corner rule for moves and for line of sight through a cell corner (as a diagonal step)",
    ),
    "max_expansions": Option(None, optional_positive_int, "iteration bound (None: none is reached)"),
}


def _theta(blocked, start, goal, resolution, corner_cutting, max_expansions, lazy):
    t0 = time.perf_counter()
    status, cells, length, evals, expanded, sight = theta_star_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        CORNER_CUTTING[corner_cutting],
        lazy,
        _NO_LIMIT if max_expansions is None else max_expansions,
    )
    elapsed = time.perf_counter() - t0
    costed = expanded - 1 if expanded > 0 else 0
    details = {"line_of_sight_checks": int(sight)}
    result = _result(status, cells, length, evals, expanded, resolution, elapsed, details, 8 * costed)
    if not result.success:
        return result
    return dataclasses.replace(result, polyline=cells.astype(np.float64))


@register_planner(
    "theta_star", _OPTIONS, "Theta*: any-angle A* whose nodes take a visible ancestor as parent"
)
def theta_star(blocked, start, goal, resolution, corner_cutting, max_expansions):
    return _theta(blocked, start, goal, resolution, corner_cutting, max_expansions, False)


@register_planner(
    "lazy_theta_star", _OPTIONS, "Lazy Theta*: Theta* checking line of sight only when a node is expanded"
)
def lazy_theta_star(blocked, start, goal, resolution, corner_cutting, max_expansions):
    return _theta(blocked, start, goal, resolution, corner_cutting, max_expansions, True)

"""Any-angle planners: Theta* and Lazy Theta*, registered behind :func:`tnapf_sim.planning.plan`.

Their paths are polylines between cell centres (``PlanResult.polyline``; ``path`` holds the
waypoint cells). Every segment has line of sight under the corner rule (see
``_anyangle_kernel.line_of_sight``), and no path is shorter than the straight line from start to
goal. Neither planner is guaranteed to stay at or below the octile (8-neighbour) optimum. Measured
on the tests' 10,000 generated maps (8,471 with a path): Theta* never exceeds it; Lazy Theta*, which
falls back to the best expanded neighbour when the assumed parent turns out hidden, exceeds it on
22 maps, by at most 17.2 % (short detours on small maps). The tests pin both
(``tests/planning/helpers.OVER_OPTIMUM``).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from tnapf_sim.planning._anyangle_kernel import theta_star_kernel
from tnapf_sim.planning._kernel_codes import CORNER_CODES
from tnapf_sim.planning.options import Option, choice, optional_positive_int
from tnapf_sim.planning.problem import PlanningProblem
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import NO_LIMIT, PlanResult, kernel_result

_OPTIONS = {
    "corner_cutting": Option(
        "forbid",
        choice(*CORNER_CODES),
        "the corner rule for moves and for line of sight through a cell corner (as a diagonal step)",
    ),
    "max_expansions": Option(None, optional_positive_int, "iteration bound (None: none is reached)"),
}


def _theta(problem: PlanningProblem, corner_cutting, max_expansions, lazy) -> PlanResult:
    blocked, start, goal = problem.blocked, problem.start, problem.goal
    t0 = time.perf_counter()
    status, cells, length, evals, expanded, sight = theta_star_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        CORNER_CODES[corner_cutting],
        lazy,
        NO_LIMIT if max_expansions is None else max_expansions,
    )
    elapsed = time.perf_counter() - t0
    costed = expanded - 1 if expanded > 0 else 0
    details = {"line_of_sight_checks": int(sight)}
    result = kernel_result(
        status, cells, length, evals, expanded, problem.resolution, elapsed, details, 8 * costed
    )
    if not result.success:
        return result
    return dataclasses.replace(result, polyline=cells.astype(np.float64))


@register_planner(
    "theta_star", _OPTIONS, "Theta*: any-angle A* whose nodes take a visible ancestor as parent"
)
def theta_star(problem: PlanningProblem, corner_cutting, max_expansions) -> PlanResult:
    return _theta(problem, corner_cutting, max_expansions, False)


@register_planner(
    "lazy_theta_star", _OPTIONS, "Lazy Theta*: Theta* checking line of sight only when a node is expanded"
)
def lazy_theta_star(problem: PlanningProblem, corner_cutting, max_expansions) -> PlanResult:
    return _theta(problem, corner_cutting, max_expansions, True)

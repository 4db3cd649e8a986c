"""Jump point search, registered behind :func:`tnapf_sim.planning.plan`: optimal like octile A*, with
far fewer open-list operations on open maps (see ``_jps_kernel``)."""

from __future__ import annotations

import time

from tnapf_sim.planning._jps_kernel import jps_kernel, work_bytes
from tnapf_sim.planning._kernel_codes import CORNER_CODES
from tnapf_sim.planning._workspace import buffer
from tnapf_sim.planning.options import Option, choice, optional_positive_int
from tnapf_sim.planning.problem import PlanningProblem
from tnapf_sim.planning.registry import register_planner
from tnapf_sim.planning.results import NO_LIMIT, PlanResult, kernel_result


@register_planner(
    "jps",
    {
        "corner_cutting": Option(
            "forbid",
            choice(*CORNER_CODES),
            "diagonal moves: 'forbid' unless both orthogonal cells are free (Moving AI), 'allow_one', "
            "'allow'",
        ),
        "max_expansions": Option(None, optional_positive_int, "bound on jump points expanded (None: none)"),
    },
    "jump point search (Harabor and Grastien): optimal 8-neighbour paths, pruned by symmetry",
)
def jps(problem: PlanningProblem, corner_cutting, max_expansions) -> PlanResult:
    blocked, start, goal = problem.blocked, problem.start, problem.goal
    work = buffer("jps", work_bytes(*blocked.shape))  # before the clock: search_time_s is the search's
    t0 = time.perf_counter()
    status, path, length, scanned, expanded, generated = jps_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        CORNER_CODES[corner_cutting],
        NO_LIMIT if max_expansions is None else max_expansions,
        work,
    )
    elapsed = time.perf_counter() - t0
    # nodes_searched counts the cells the jumps scanned; the paper's count (8 per expansion, as for
    # A*) counts the jump points expanded, which is what JPS saves on
    details = {"jump_points_generated": int(generated)}
    costed = expanded - 1 if expanded > 0 else 0
    return kernel_result(
        status, path, length, scanned, expanded, problem.resolution, elapsed, details, 8 * costed
    )

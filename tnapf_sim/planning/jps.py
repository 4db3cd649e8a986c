"""Jump point search, registered behind :func:`tnapf_sim.planning.plan`: optimal like octile A*, with
far fewer open-list operations on open maps (see ``_jps_kernel``)."""

from __future__ import annotations

import time

from tnapf_sim.grid.moves import CORNER_CUTTING
from tnapf_sim.planning._jps_kernel import jps_kernel
from tnapf_sim.planning.base import Option, choice, optional_positive_int, register_planner
from tnapf_sim.planning.planners import _NO_LIMIT, _result


@register_planner(
    "jps",
    {
        "corner_cutting": Option(
            "forbid",
            choice(*CORNER_CUTTING),
            "diagonal moves: 'forbid' unless both orthogonal cells are free (Moving AI), 'allow_one', "
            "'allow'",
        ),
        "max_expansions": Option(None, optional_positive_int, "bound on jump points expanded (None: none)"),
    },
    "jump point search (Harabor and Grastien): optimal 8-neighbour paths, pruned by symmetry",
)
def jps(blocked, start, goal, resolution, corner_cutting, max_expansions):
    t0 = time.perf_counter()
    status, path, length, scanned, expanded, generated = jps_kernel(
        blocked,
        start[0],
        start[1],
        goal[0],
        goal[1],
        CORNER_CUTTING[corner_cutting],
        _NO_LIMIT if max_expansions is None else max_expansions,
    )
    elapsed = time.perf_counter() - t0
    # nodes_searched counts the cells the jumps scanned; the paper's count (8 per expansion, as for
    # A*) counts the jump points expanded, which is what JPS saves on
    details = {"jump_points_generated": int(generated)}
    costed = expanded - 1 if expanded > 0 else 0
    return _result(status, path, length, scanned, expanded, resolution, elapsed, details, 8 * costed)

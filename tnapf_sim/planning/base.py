"""The planner interface's front door, :func:`plan`, and (for existing imports) the names of the
modules it is built from: ``results`` (PlanResult, PlanStatus, the result builder), ``options``
(Option and its converters), ``problem`` (PlanningProblem) and ``registry`` (GlobalPlanner,
create_planner, the registry and plugins)."""

from __future__ import annotations

import time
from typing import Any

from tnapf_sim.planning.options import (  # noqa: F401  (re-exported)
    Option,
    boolean,
    check_options,
    choice,
    non_negative_int,
    optional_non_negative_int,
    optional_positive_int,
    parse_option,
    positive_float,
    positive_int,
)
from tnapf_sim.planning.problem import Cell, Costmap, PlanningProblem, make_problem  # noqa: F401
from tnapf_sim.planning.registry import (  # noqa: F401  (re-exported)
    ENTRY_POINT_GROUP,
    FunctionPlanner,
    GlobalPlanner,
    PlannerFn,
    PlannerSpec,
    available_planners,
    create_planner,
    planner_for_plan,
    planner_options,
    planner_spec,
    register_planner,
    register_planner_class,
    resolve_options,
)
from tnapf_sim.planning.results import (  # noqa: F401  (re-exported)
    NO_LIMIT,
    PlanResult,
    PlanStatus,
    kernel_result,
    path_shape,
    replaced,
    status_of_error,
)


def plan(costmap: Costmap, start: Cell, goal: Cell, planner: str = "astar", **options: Any) -> PlanResult:
    """Plan a path of 8-neighbour cells from ``start`` to ``goal`` (both ``(row, col)``):
    ``create_planner(planner, **options).plan(costmap, start, goal)``, in one call.

    Args:
        costmap: an :class:`~tnapf_sim.grid.occupancy.OccupancyGrid` (unknown cells are blocked),
            a :class:`~tnapf_sim.grid.costmap.CostGrid` (its lethal, inscribed and unknown cells
            are blocked; a cost-aware planner reads its costs), any object with a ``cost_grid()``
            method returning a CostGrid, or a 2-D array whose non-zero cells are blocked
            (resolution 1, so lengths in metres equal lengths in cells).
        start: start cell.
        goal: goal cell.
        planner: a name from :func:`available_planners` (a built-in or an installed plugin).
        **options: planner options; see ``planner_options(name)``.

    Raises:
        UnknownPlannerError, UnknownOptionError, PluginError, GridError, OutOfBoundsError,
        OccupiedCellError.
    """
    t0 = time.perf_counter()
    configured = planner_for_plan(planner, options)
    if isinstance(configured, FunctionPlanner):
        return configured.plan_since(costmap, start, goal, t0)
    result = configured.plan(costmap, start, goal)
    return replaced(result, planner=planner, time_s=time.perf_counter() - t0)

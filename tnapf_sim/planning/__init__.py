"""Planners behind one interface: ``plan(grid, start, goal, planner=NAME, **options)``."""

from tnapf_sim.planning import anyangle as _anyangle  # noqa: F401  (registers Theta*, Lazy Theta*)
from tnapf_sim.planning import apf as _apf  # noqa: F401  (registers the classic potential field)
from tnapf_sim.planning import jps as _jps  # noqa: F401  (registers jump point search)
from tnapf_sim.planning import planners as _planners  # noqa: F401  (registers the planners)
from tnapf_sim.planning.base import (
    PlanResult,
    PlanStatus,
    available_planners,
    parse_option,
    plan,
    planner_options,
    resolve_options,
)

__all__ = [
    "PlanResult",
    "PlanStatus",
    "available_planners",
    "parse_option",
    "plan",
    "planner_options",
    "resolve_options",
]

"""What a planner returns: :class:`PlanResult` and :class:`PlanStatus`, and the one builder of a
result from a search kernel's output that every built-in planner uses (:func:`kernel_result`)."""

from __future__ import annotations

import enum
import time
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

import numpy as np

from tnapf_sim.errors import OccupiedCellError, OutOfBoundsError, PlanningError
from tnapf_sim.planning._kernel_codes import BOUND_HIT, FOUND
from tnapf_sim.planning._kernels_common import cell_path_shape

#: The iteration bound that is never reached: what a planner's ``max_expansions=None`` means.
NO_LIMIT = np.iinfo(np.int64).max


class PlanStatus(enum.StrEnum):
    """How a plan ended. Requests that cannot start raise instead (see :func:`plan`); the
    pipeline records their statuses, START_OCCUPIED to GOAL_OUT_OF_BOUNDS, from those errors."""

    OK = "ok"
    NO_PATH = "no_path"
    ITERATION_BOUND = "iteration_bound"
    # the classic potential field's three failures (the paper's Figure 6), see planning/apf.py
    LOCAL_MINIMUM = "local_minimum"
    TRAPPED = "trapped"
    GOAL_UNREACHABLE_NEAR_OBSTACLE = "goal_unreachable_near_obstacle"
    START_OCCUPIED = "start_occupied"
    GOAL_OCCUPIED = "goal_occupied"
    START_OUT_OF_BOUNDS = "start_out_of_bounds"
    GOAL_OUT_OF_BOUNDS = "goal_out_of_bounds"


def status_of_error(exc: PlanningError) -> PlanStatus | None:
    """The status of a request :func:`plan` refused (None for a malformed one)."""
    goal = getattr(exc, "which", None) == "goal"
    if isinstance(exc, OccupiedCellError):
        return PlanStatus.GOAL_OCCUPIED if goal else PlanStatus.START_OCCUPIED
    if isinstance(exc, OutOfBoundsError):
        return PlanStatus.GOAL_OUT_OF_BOUNDS if goal else PlanStatus.START_OUT_OF_BOUNDS
    return None


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What every planner returns.

    Attributes:
        success: whether ``path`` joins start and goal (``status`` is OK).
        path: ``(N, 2)`` int64 cells ``(row, col)`` from start to goal; empty when unsuccessful.
        length_m: path length in metres (cells times resolution); ``inf`` when unsuccessful.
        length_cells: path length in cell edges (straight 1, diagonal sqrt 2).
        nodes_searched: distinct cells whose cost (F, or the attraction potential) was evaluated;
            the start is given, not evaluated (so the paper's Figure 5(a) counts nine).
        nodes_expanded: cells taken from the open set (A*) or stepped on (tnapf).
        time_s: wall time of the :func:`plan` call, validation and result packing included.
        planner: registry name of the planner that ran.
        reason: why it failed, in words, beside ``status``; empty on success.
        search_counts: ``(H, W)`` int32, how many times each cell's cost was evaluated.
        details: planner-specific figures (tnapf: step counts per mode, masks of virtual
            obstacles and of the switching area).
        search_time_s: wall time of the compiled search alone. On a 20 x 20 map the Python around
            it costs more than the search itself, so this is the time to compare planners by.
        nodes_paper: the paper's count of searched nodes, repeats included: 8 per A* expansion
            whose neighbours were costed, 3 per group of cells a three-neighbour step looks at
            (first look and every turn of the pose vector), 1 per attraction step, 4 per
            global_planner expansion (docs/algorithm.md, "Node counts").
        straight_steps, diagonal_steps: the path's 0.1 m-style grid steps (a cell path's length is
            straight + sqrt 2 x diagonal cells, as every length in the paper's Table 1); None for
            a continuous polyline.
        monotone: whether neither coordinate ever moves away from the goal along the path
            (``False`` when unsuccessful).
        polyline: ``(M, 2)`` float ``(row, col)`` points of a continuous path (cell centres at
            integers), for planners that return one (global_planner); None for cell paths.
    """

    success: bool
    path: np.ndarray
    length_m: float
    length_cells: float
    nodes_searched: int
    nodes_expanded: int
    time_s: float
    planner: str
    reason: str = ""
    search_counts: np.ndarray | None = None
    details: Mapping[str, Any] = field(default_factory=dict)
    search_time_s: float = 0.0
    nodes_paper: int = 0
    straight_steps: int | None = None
    diagonal_steps: int | None = None
    monotone: bool = False
    polyline: np.ndarray | None = None
    status: PlanStatus = PlanStatus.OK

    def points(self) -> np.ndarray:
        """The path as float ``(row, col)`` points: the polyline if there is one, else the cells."""
        return np.asarray(self.path if self.polyline is None else self.polyline, dtype=float)


_FIELDS = frozenset(f.name for f in fields(PlanResult))
#: the fields with a plain default (details, whose default is a new dict, is always given)
_DEFAULTS = {f.name: f.default for f in fields(PlanResult) if f.default is not MISSING}


def replaced(result: PlanResult, **changes: Any) -> PlanResult:
    """``dataclasses.replace(result, **changes)`` without the frozen ``__init__`` (one
    ``object.__setattr__`` per field, and replace's own field walk): :func:`plan` fills in the
    planner's name, the total time and the step counts of every result this way, and on a small
    map replace took a third of the Python around the search. A new object, so a result a plugin
    keeps is never changed."""
    unknown = changes.keys() - _FIELDS
    if unknown:
        raise TypeError(f"PlanResult has no field {sorted(unknown)[0]!r}")
    new = object.__new__(type(result))
    new.__dict__.update(result.__dict__)
    new.__dict__.pop(_UNSEEN, None)
    new.__dict__.update(changes)
    return new


REASONS = {
    PlanStatus.OK: "",
    PlanStatus.NO_PATH: "no path joins start and goal",
    PlanStatus.ITERATION_BOUND: "the iteration bound was reached before the goal",
}
# a kernel's status code -> (status, reason), looked up by the int: hashing an enum member runs
# Python code, a measurable part of a small map's plan()
_CODE_AND_REASON = {
    FOUND: (PlanStatus.OK, REASONS[PlanStatus.OK]),
    BOUND_HIT: (PlanStatus.ITERATION_BOUND, REASONS[PlanStatus.ITERATION_BOUND]),
}
_NO_PATH_AND_REASON = (PlanStatus.NO_PATH, REASONS[PlanStatus.NO_PATH])
_INF = float("inf")
#: A key that :func:`kernel_result` puts in a new result's ``__dict__`` and :func:`finished` takes
#: out. It is no field, so repr, ==, replace and asdict never see it. A result that still has it
#: has been seen by nobody but the planner function that made it, so finished fills that result
#: in instead of copying it (the copy was a tenth of a small map's plan()); a result a plugin
#: keeps and returns again has lost the key, and is copied.
_UNSEEN = "_unseen_by_plan"


def kernel_result(
    status,
    path,
    length_cells,
    evals,
    expanded,
    resolution,
    search_time,
    details=None,
    nodes_paper=None,
    searched=None,
) -> PlanResult:
    """A :class:`PlanResult` from what a search kernel returned: its status code (FOUND, NO_PATH,
    BOUND_HIT), the path cells, the length in cells, the per-cell evaluation counts, the number of
    expansions; ``resolution`` (m per cell), the search's wall time, the planner's ``details``, its
    paper-style node count and, from a kernel that counts them, the cells evaluated (else counted
    here from ``evals``: 0.15 ms on a 1024 x 1024 map). :func:`~tnapf_sim.planning.plan` fills in
    the rest (planner name, total time, step counts)."""
    ok = status == FOUND
    code, reason = _CODE_AND_REASON.get(status, _NO_PATH_AND_REASON)
    new = object.__new__(PlanResult)
    values = new.__dict__
    values.update(_DEFAULTS)
    # one assignment per field rather than the frozen __init__'s object.__setattr__ each, or a
    # keyword dictionary: either was a tenth of a small map's plan()
    values["success"] = ok
    values["path"] = path
    values["length_m"] = float(length_cells) * resolution if ok else _INF
    values["length_cells"] = float(length_cells) if ok else _INF
    values["nodes_searched"] = int(np.count_nonzero(evals) if searched is None else searched)
    values["nodes_expanded"] = int(expanded)
    values["nodes_paper"] = 0 if nodes_paper is None else int(nodes_paper)
    values["time_s"] = 0.0
    values["planner"] = ""
    values["reason"] = reason
    values["status"] = code
    values["search_counts"] = evals
    values["details"] = details or {}
    values["search_time_s"] = search_time
    values[_UNSEEN] = True
    return new


def finished(result: PlanResult, planner: str, t0: float, start, goal) -> PlanResult:
    """:func:`replaced` with the planner's name, the time since ``t0`` and :func:`path_shape`, as
    :func:`~tnapf_sim.planning.plan` ends every call: the common case (a cell path) without the
    dictionaries between them, which on a small map cost a tenth of the call. A result fresh from
    :func:`kernel_result` is filled in itself rather than copied (see ``_UNSEEN``)."""
    values = result.__dict__
    if values.pop(_UNSEEN, False):
        new = result
    else:
        new = object.__new__(type(result))
        values = new.__dict__
        values.update(result.__dict__)
    values["planner"] = planner
    if result.success and result.polyline is None and result.path.dtype.kind == "i":
        straight, diagonal, monotone = cell_path_shape(result.path, start[0], start[1], goal[0], goal[1])
        values["straight_steps"] = int(straight)
        values["diagonal_steps"] = int(diagonal)
        values["monotone"] = bool(monotone)
    else:
        values.update(path_shape(result, start, goal))
    values["time_s"] = time.perf_counter() - t0
    return new


def path_shape(result: PlanResult, start: tuple[int, int], goal: tuple[int, int]) -> dict[str, Any]:
    """Step counts and monotonicity of a result's path (see :class:`PlanResult`)."""
    if not result.success:
        return {"straight_steps": None, "diagonal_steps": None, "monotone": False}
    if result.polyline is None and result.path.dtype.kind == "i":
        # a cell path, the common case, in one compiled pass (the numpy below costs more than
        # a small search)
        straight, diagonal, monotone = cell_path_shape(result.path, start[0], start[1], goal[0], goal[1])
        return {"straight_steps": int(straight), "diagonal_steps": int(diagonal), "monotone": bool(monotone)}
    pts = result.points()
    steps = np.diff(pts, axis=0)
    direction = np.sign(np.subtract(goal, start))
    # A step moves away from the goal along an axis when it goes against the start-to-goal sign,
    # or at all along an axis on which start and goal agree.
    away = np.where(direction == 0, np.abs(steps) > 1e-9, steps * direction < -1e-9)
    shape: dict[str, Any] = {"monotone": not bool(away.any())}
    if result.polyline is None:
        moved = np.abs(steps).sum(axis=1)
        shape["straight_steps"] = int((moved == 1).sum())
        shape["diagonal_steps"] = int((moved == 2).sum())
    else:
        shape["straight_steps"] = shape["diagonal_steps"] = None
    return shape

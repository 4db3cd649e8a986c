"""The planner interface: PlanResult, option validation, the registry and :func:`plan`."""

from __future__ import annotations

import difflib
import enum
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tnapf_sim.errors import (
    GridError,
    OccupiedCellError,
    OutOfBoundsError,
    PlanningError,
    UnknownOptionError,
    UnknownPlannerError,
)
from tnapf_sim.grid.costmap import CostGrid
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.planning._kernels_common import cell_path_shape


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


@dataclass(frozen=True)
class Option:
    """One planner option: its default and how a value is checked and converted."""

    default: Any
    convert: Callable[[Any], Any]
    doc: str


def choice(*names: str) -> Callable[[Any], str]:
    def convert(value: Any) -> str:
        if value not in names:
            hint = difflib.get_close_matches(str(value), names, n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise ValueError(f"expected one of {', '.join(map(repr, names))}, got {value!r}{extra}")
        return value

    return convert


def positive_int(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value <= 0:
        raise ValueError(f"expected a positive integer, got {value!r}")
    return int(value)


def non_negative_int(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"expected a non-negative integer, got {value!r}")
    return int(value)


def positive_float(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"expected a positive number, got {value!r}")
    if not math.isfinite(float(value)) or value <= 0:
        raise ValueError(f"expected a positive number, got {value!r}")
    return float(value)


def boolean(value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"expected true or false, got {value!r}")
    return bool(value)


def optional_positive_int(value: Any) -> int | None:
    return None if value is None else positive_int(value)


PlannerFn = Callable[..., PlanResult]


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner: its name, its function, its options and a one-line summary;
    ``wants_costs`` planners are given the grid itself (a CostGrid's costs), not a blocked mask."""

    name: str
    func: PlannerFn
    options: Mapping[str, Option]
    summary: str
    wants_costs: bool = False


_REGISTRY: dict[str, PlannerSpec] = {}


def register_planner(
    name: str, options: Mapping[str, Option], summary: str, wants_costs: bool = False
) -> Callable[[PlannerFn], PlannerFn]:
    """Decorator: make ``func(blocked, start, goal, resolution, **options)`` findable as ``name``.

    With ``wants_costs`` the planner gets the grid as :func:`plan` was given it (a cost grid, an
    OccupancyGrid or an array) instead of the blocked mask, and reads costs from it.
    """

    def deco(func: PlannerFn) -> PlannerFn:
        if name in _REGISTRY:
            raise ValueError(f"planner {name!r} is already registered")
        _REGISTRY[name] = PlannerSpec(name, func, dict(options), summary, wants_costs)
        return func

    return deco


def available_planners() -> dict[str, str]:
    """Registered planner names with a one-line summary each."""
    return {name: spec.summary for name, spec in sorted(_REGISTRY.items())}


def planner_options(name: str) -> dict[str, Any]:
    """Default options of a planner."""
    return {k: opt.default for k, opt in _get_spec(name).options.items()}


def planner_spec(name: str) -> PlannerSpec:
    """A registered planner's spec: its options with defaults and documentation."""
    return _get_spec(name)


def _get_spec(name: str) -> PlannerSpec:
    try:
        return _REGISTRY[name]
    except KeyError:
        hint = difflib.get_close_matches(str(name), list(_REGISTRY), n=1)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise UnknownPlannerError(
            f"unknown planner {name!r}; registered: {', '.join(sorted(_REGISTRY))}{extra}"
        ) from None


def resolve_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults merged with ``options``, each checked; unknown names are errors with a suggestion."""
    spec = _get_spec(name)
    resolved = {k: opt.default for k, opt in spec.options.items()}
    if not options:
        return resolved
    for key, value in options.items():
        if key not in spec.options:
            hint = difflib.get_close_matches(key, list(spec.options), n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            valid = ", ".join(sorted(spec.options)) or "none"
            raise UnknownOptionError(f"planner {name!r} has no option {key!r} (options: {valid}){extra}")
        try:
            resolved[key] = spec.options[key].convert(value)
        except ValueError as exc:
            raise UnknownOptionError(f"planner {name!r} option {key!r}: {exc}") from None
    return resolved


def parse_option(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` from a command line: VALUE as an int, a float, true/false, none, or text.

    Only the syntax is checked here; :func:`resolve_options` checks names and values per planner.
    """
    name, sep, value = text.partition("=")
    name = name.strip()
    value = value.strip()
    if not sep or not name or not value:
        raise ValueError(f"expected NAME=VALUE, got {text!r}")
    for parse in (int, float):
        try:
            return name, parse(value)
        except ValueError:
            pass
    words = {"true": True, "false": False, "none": None}
    return name, words.get(value.lower(), value)


def _as_blocked(grid: CostGrid | OccupancyGrid | np.ndarray) -> tuple[np.ndarray, float]:
    if isinstance(grid, CostGrid):
        grid = grid.grid
    if isinstance(grid, OccupancyGrid):
        return np.ascontiguousarray(grid.blocked(unknown_is_blocked=True), dtype=np.uint8), grid.resolution
    arr = np.asarray(grid)
    if arr.dtype == bool and arr.ndim == 2 and arr.size and arr.flags.c_contiguous:
        return arr.view(np.uint8), 1.0  # 0 and 1 already: no copy (no kernel writes to it)
    if arr.ndim != 2 or arr.size == 0:
        raise GridError(f"grid must be a non-empty 2-D array or an OccupancyGrid, got shape {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise GridError(f"grid array must be boolean or numeric (non-zero = blocked), got dtype {arr.dtype}")
    if arr.dtype == bool:
        return np.ascontiguousarray(arr).view(np.uint8), 1.0
    return np.ascontiguousarray(arr != 0, dtype=np.uint8), 1.0


def _as_cell(name: str, cell: Any, shape: tuple[int, int], blocked: np.ndarray) -> tuple[int, int]:
    try:
        r, c = cell
        if isinstance(r, (bool, np.bool_)) or isinstance(c, (bool, np.bool_)):
            raise TypeError
        r_i, c_i = int(r), int(c)
        if r_i != r or c_i != c:
            raise TypeError
    except (TypeError, ValueError):
        raise PlanningError(f"{name} must be a (row, col) pair of integers, got {cell!r}") from None
    if not (0 <= r_i < shape[0] and 0 <= c_i < shape[1]):
        raise OutOfBoundsError(f"{name} cell {(r_i, c_i)} is outside the {shape[0]} x {shape[1]} grid", name)
    if blocked[r_i, c_i]:
        raise OccupiedCellError(f"{name} cell {(r_i, c_i)} is occupied (or unknown)", name)
    return r_i, c_i


def plan(
    grid: CostGrid | OccupancyGrid | np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    planner: str = "astar",
    **options: Any,
) -> PlanResult:
    """Plan a path of 8-neighbour cells from ``start`` to ``goal`` (both ``(row, col)``).

    Args:
        grid: an :class:`OccupancyGrid` (unknown cells are blocked), a :class:`CostGrid` (its
            lethal, inscribed and unknown cells are blocked; a cost-aware planner reads its
            costs), or a 2-D array whose non-zero cells are blocked (resolution 1, so lengths in
            metres equal lengths in cells).
        start: start cell.
        goal: goal cell.
        planner: a name from :func:`available_planners`.
        **options: planner options; see ``planner_options(name)``.

    Raises:
        UnknownPlannerError, UnknownOptionError, GridError, OutOfBoundsError, OccupiedCellError.
    """
    t0 = time.perf_counter()
    spec = _get_spec(planner)
    resolved = resolve_options(planner, options)
    blocked, resolution = _as_blocked(grid)
    s = _as_cell("start", start, blocked.shape, blocked)
    g = _as_cell("goal", goal, blocked.shape, blocked)
    result = spec.func(grid if spec.wants_costs else blocked, s, g, resolution, **resolved)
    # The result was made just now by the planner and nobody else holds it: its last fields are
    # set in place (dataclasses.replace, which builds it again, cost more than a small search).
    for key, value in path_shape(result, s, g).items():
        object.__setattr__(result, key, value)
    object.__setattr__(result, "planner", planner)
    object.__setattr__(result, "time_s", time.perf_counter() - t0)
    return result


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

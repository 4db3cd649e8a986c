"""Global planners by name, Nav2-style: the :class:`GlobalPlanner` protocol, the registry and plugins.

A global planner is an object configured once with its options and then asked for plans:
``create_planner("astar", heuristic="octile").plan(costmap, start, goal) -> PlanResult``. The
options are checked when it is created (an unknown name or a bad value is one line, with a
did-you-mean). :func:`tnapf_sim.planning.plan` is the functional front door over the same objects
and gives the same results.

Built-in planners are functions registered with :func:`register_planner`; each is called as
``func(problem, **options)`` with one checked :class:`~tnapf_sim.planning.problem.PlanningProblem`
(the blocked mask, start, goal, resolution and the map as given, for cost-aware planners).

**Plugins.** Other installed packages add planners through the entry-point group
``tnapf_sim.planners`` (:data:`ENTRY_POINT_GROUP`), for example in their ``pyproject.toml``::

    [project.entry-points."tnapf_sim.planners"]
    my_planner = "my_package.planning:MyPlanner"        # a GlobalPlanner class, or
    my_planner = "my_package.planning:register"         # a registration function

The entry point's name is the planner's name. It is loaded lazily, the first time that name is
asked for and is not a built-in (so a broken plugin breaks only requests for it). What it loads
to is either

- a class: ``cls(**options)`` makes a :class:`GlobalPlanner` (a ``plan(costmap, start, goal)``
  method returning a PlanResult). Its class attribute ``options`` (a mapping of names to
  :class:`~tnapf_sim.planning.options.Option`), if it has one, declares and checks its options;
  otherwise they are its constructor's keyword parameters with defaults, passed as given. Its
  ``summary`` attribute (or its docstring's first line) is its one-line description; or
- a function called with no arguments that registers the planner (with :func:`register_planner`
  or :func:`register_planner_class`), and possibly others.

A plugin that fails to load, or loads to something else, is a :class:`~tnapf_sim.errors.PluginError`
naming the entry point and its distribution.
"""

from __future__ import annotations

import importlib.metadata
import inspect
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from tnapf_sim.errors import PluginError, UnknownOptionError, UnknownPlannerError, suggest
from tnapf_sim.planning.options import Option, check_options
from tnapf_sim.planning.problem import Cell, Costmap, PlanningProblem, make_problem
from tnapf_sim.planning.results import PlanResult, finished

#: The entry-point group other packages add planners to.
ENTRY_POINT_GROUP = "tnapf_sim.planners"


@runtime_checkable
class GlobalPlanner(Protocol):
    """A planner configured with its options; ``plan`` may be called any number of times."""

    def plan(self, costmap: Costmap, start: Cell, goal: Cell) -> PlanResult:
        """A path of cells from ``start`` to ``goal`` (both ``(row, col)``) on ``costmap``."""
        ...


PlannerFn = Callable[..., PlanResult]


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner: its name, its options and a one-line summary, and how to build it
    (``func(problem, **options)`` for a built-in function, ``factory(**options)`` for a class)."""

    name: str
    func: PlannerFn | None
    options: Mapping[str, Option]
    summary: str
    factory: Callable[..., GlobalPlanner] | None = None


_REGISTRY: dict[str, PlannerSpec] = {}


def _add(spec: PlannerSpec) -> None:
    if spec.name in _REGISTRY:
        raise ValueError(f"planner {spec.name!r} is already registered")
    _REGISTRY[spec.name] = spec


def register_planner(
    name: str, options: Mapping[str, Option], summary: str
) -> Callable[[PlannerFn], PlannerFn]:
    """Decorator: make ``func(problem: PlanningProblem, **options) -> PlanResult`` findable as ``name``."""

    def deco(func: PlannerFn) -> PlannerFn:
        _add(PlannerSpec(name, func, dict(options), summary))
        return func

    return deco


def _class_options(cls: type) -> dict[str, Option]:
    declared = getattr(cls, "options", None)
    if isinstance(declared, Mapping):
        return dict(declared)
    params = inspect.signature(cls).parameters.values()
    keyword = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return {
        p.name: Option(p.default, lambda value: value, "")
        for p in params
        if p.kind in keyword and p.default is not inspect.Parameter.empty
    }


def register_planner_class(name: str, cls: type, summary: str | None = None) -> type:
    """Make the :class:`GlobalPlanner` class ``cls`` findable as ``name`` (see the module docstring)."""
    if not callable(getattr(cls, "plan", None)):
        raise TypeError(f"{cls!r} has no plan(costmap, start, goal) method")
    doc = (inspect.getdoc(cls) or "").strip().splitlines()
    text = summary or getattr(cls, "summary", None) or (doc[0] if doc else name)
    _add(PlannerSpec(name, None, _class_options(cls), str(text), factory=cls))
    return cls


def _entry_points() -> list[Any]:
    return list(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP))


def _where(ep: Any) -> str:
    dist = getattr(getattr(ep, "dist", None), "name", None) or "an unknown distribution"
    return f"planner plugin {ep.name!r} (entry point {ep.name} = {ep.value!r} of {dist})"


def _load_entry_point(ep: Any) -> None:
    try:
        target = ep.load()
    except Exception as exc:
        raise PluginError(f"{_where(ep)} failed to load: {type(exc).__name__}: {exc}") from exc
    try:
        if isinstance(target, type):
            register_planner_class(ep.name, target)
        elif callable(target):
            target()
        else:
            raise TypeError(
                f"it loads to {target!r}, neither a GlobalPlanner class nor a registration function"
            )
    except PluginError:
        raise
    except Exception as exc:
        raise PluginError(f"{_where(ep)} is broken: {type(exc).__name__}: {exc}") from exc
    if ep.name not in _REGISTRY:
        raise PluginError(f"{_where(ep)} was loaded but registered no planner {ep.name!r}")


def _spec(name: str) -> PlannerSpec:
    spec = _REGISTRY.get(name)
    if spec is not None:
        return spec
    plugins = _entry_points()
    for ep in plugins:
        if ep.name == name:
            _load_entry_point(ep)
            return _REGISTRY[name]
    names = sorted(set(_REGISTRY) | {ep.name for ep in plugins})
    raise UnknownPlannerError(
        f"unknown planner {name!r}; registered: {', '.join(names)}{suggest(name, names)}"
    )


def available_planners() -> dict[str, str]:
    """Planner names with a one-line summary each: the registered ones and the plugins installed
    but not loaded yet."""
    found = {name: spec.summary for name, spec in _REGISTRY.items()}
    for ep in _entry_points():
        found.setdefault(ep.name, f"{_where(ep)}, loaded on first use")
    return dict(sorted(found.items()))


def planner_spec(name: str) -> PlannerSpec:
    """A planner's spec: its options with defaults and documentation (loads a plugin if need be)."""
    return _spec(name)


def planner_options(name: str) -> dict[str, Any]:
    """Default options of a planner."""
    return {k: opt.default for k, opt in _spec(name).options.items()}


def resolve_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults merged with ``options``, each checked; unknown names are errors with a suggestion."""
    spec = _spec(name)
    if spec.factory is not None and not isinstance(getattr(spec.factory, "options", None), Mapping):
        # a plugin class's own keyword parameters: names checked here, values by the class
        unknown = [k for k in options if k not in spec.options]
        if unknown and not _takes_any_keyword(spec.factory):
            check_options(name, spec.options, {unknown[0]: None})
        return {**{k: o.default for k, o in spec.options.items()}, **options}
    return check_options(name, spec.options, options)


def _takes_any_keyword(cls: Callable[..., Any]) -> bool:
    return any(p.kind is inspect.Parameter.VAR_KEYWORD for p in inspect.signature(cls).parameters.values())


class FunctionPlanner:
    """A registered planner function with its options checked once: a :class:`GlobalPlanner`."""

    def __init__(self, spec: PlannerSpec, options: Mapping[str, Any]):
        self.name = spec.name
        self.options = dict(options)
        self._func = spec.func

    def __repr__(self) -> str:
        return f"FunctionPlanner({self.name!r}, {self.options!r})"

    def plan(self, costmap: Costmap, start: Cell, goal: Cell) -> PlanResult:
        return self.plan_since(costmap, start, goal, time.perf_counter())

    def plan_since(self, costmap: Costmap, start: Cell, goal: Cell, t0: float) -> PlanResult:
        """:meth:`plan`, with ``time_s`` counted from ``t0`` (:func:`plan` includes option checks)."""
        problem: PlanningProblem = make_problem(costmap, start, goal)
        result = self._func(problem, **self.options)
        return finished(result, self.name, t0, problem.start, problem.goal)


#: (id of the spec, the options as given) -> (the spec, the options checked and converted, a planner
#: configured with them). Every plan() call configures its planner anew, and checking the same
#: options again took about a tenth of a small map's plan(). Keyed on each value's type too (1 and
#: True are equal keys, but a converter may take one and refuse the other); options that cannot be
#: hashed are not kept.
_RESOLVED: dict[tuple, tuple[PlannerSpec, dict[str, Any], FunctionPlanner]] = {}
_RESOLVED_MAX = 256


def _kept_function_planner(spec: PlannerSpec, options: Mapping[str, Any]) -> FunctionPlanner:
    key = (id(spec), *options.items(), *map(type, options.values()))
    try:
        kept = _RESOLVED.get(key)
    except TypeError:  # an unhashable value (a list): checked every time
        return FunctionPlanner(spec, resolve_options(spec.name, options))
    if kept is not None and kept[0] is spec:
        return kept[2]
    resolved = resolve_options(spec.name, options)
    if len(_RESOLVED) >= _RESOLVED_MAX:
        _RESOLVED.clear()
    planner = FunctionPlanner(spec, resolved)
    _RESOLVED[key] = (spec, resolved, planner)
    return planner


def planner_for_plan(name: str, options: Mapping[str, Any]) -> GlobalPlanner:
    """:func:`create_planner` for :func:`~tnapf_sim.planning.plan`, which never hands its planner
    out: a function planner is configured once per set of options and kept."""
    spec = _spec(name)
    if spec.factory is None:
        return _kept_function_planner(spec, options)
    return create_planner(name, **options)


def create_planner(name: str, **options: Any) -> GlobalPlanner:
    """The planner registered as ``name`` (built-in or plugin), configured with ``options``.

    Raises:
        UnknownPlannerError, UnknownOptionError, PluginError.
    """
    spec = _spec(name)
    if spec.factory is None:
        kept = _kept_function_planner(spec, options)
        return FunctionPlanner(spec, kept.options)  # its own, since the caller may change it
    resolved = resolve_options(name, options)
    try:
        return spec.factory(**resolved)
    except (TypeError, ValueError) as exc:
        raise UnknownOptionError(f"planner {name!r}: {exc}") from None

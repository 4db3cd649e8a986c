"""Controllers and goal checkers by name, as Nav2's controller server loads its plugins.

:data:`CONTROLLERS` holds controller factories, ``factory(config, dt)`` with the drive's
:class:`~tnapf_sim.nav.config.NavConfig` and the control period; the built-in
``regulated_pure_pursuit`` (also ``pure_pursuit``) reads ``config.controller``; ``dwb`` and
``mppi`` (Nav2's DWB and MPPI, ``control.dwb`` and ``control.mppi``) and controllers of other
packages read ``config.controller_params``, a mapping with Nav2's parameter names (a critic's as
``PathDist.scale`` or nested, ``PathDist: {scale: ...}``); an unknown name is a one-line
ConfigError with the closest valid one (:func:`check_controller_params` checks them before a
run). A controller that reads the costmap has ``set_costmap(view)``: the navigator hands it a
``control.cost_view.CostView`` of the drive's costmap when the drive starts and whenever the
costs change. :data:`GOAL_CHECKERS` likewise, ``factory(config)``.
Both find parts of other installed packages through their entry-point groups
(``tnapf_sim.controllers``, ``tnapf_sim.goal_checkers``); see docs/plugins.md.

Every command a controller gives goes through the same checks in the navigator: projected along
its arc it must keep clear of the map (else the controller is asked again with ``attempt`` one
higher, up to :data:`COMMAND_ATTEMPTS` tries, then the robot backs up), then the collision
monitor's slowdown and stop zones.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from typing import Any, Protocol, runtime_checkable

import numpy as np

from tnapf_sim.config_tree import build, set_dotted
from tnapf_sim.control.cost_view import CostView
from tnapf_sim.control.dwb import DWB, DWBConfig
from tnapf_sim.control.goal_checker import GoalChecker
from tnapf_sim.control.mppi import MPPI, MPPIConfig
from tnapf_sim.control.pure_pursuit import RegulatedPurePursuit
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.plugins import Registry
from tnapf_sim.types import Pose2D, Twist2D

#: How many commands the navigator asks for in one control step when the projected ones do not
#: keep clear (regulated pure pursuit halves its lookahead each time, following the path more
#: tightly past a corner).
COMMAND_ATTEMPTS = 3


@runtime_checkable
class Controller(Protocol):
    """A path follower (Nav2's controller plugin)."""

    #: distance (m) to the point the last command aims at (pure pursuit's carrot); the command
    #: check projects a command no further than this (``math.inf``: the check's own horizon)
    carrot_distance: float

    def set_path(self, waypoints: np.ndarray) -> None:
        """A new path to follow (world x, y; the robot is at its start)."""
        ...

    def compute_command(self, pose: Pose2D, velocity: Twist2D, attempt: int = 0) -> Twist2D | None:
        """The velocity command at ``pose`` moving at ``velocity``. ``attempt`` > 0: the previous
        command of this control step was refused by the command check; follow more tightly if
        the controller can (the call must not change its state differently from attempt 0).
        None: the controller has no valid command (Nav2's NoValidControl); the robot backs up
        and replans."""
        ...


class RegulatedPurePursuitController:
    """Nav2's regulated pure pursuit (``control.pure_pursuit``) as a controller plugin."""

    def __init__(self, config: NavConfig, dt: float) -> None:
        self.config = config.controller
        self.follower = RegulatedPurePursuit(config.controller, dt=dt)
        self._turn_rate = 0.0

    @property
    def carrot_distance(self) -> float:
        return self.follower.last_carrot_distance

    def set_path(self, waypoints: np.ndarray) -> None:
        self.follower.set_path(waypoints)

    def compute_command(self, pose: Pose2D, velocity: Twist2D, attempt: int = 0) -> Twist2D:
        if attempt == 0:
            self._turn_rate = self.follower.turn_rate
        # every try starts from the same turn-rate ramp
        self.follower.turn_rate = self._turn_rate
        lookahead = None if attempt == 0 else self.config.lookahead_dist / 2**attempt
        return self.follower.compute_command(pose, velocity, lookahead)


PARAMS_KEY = "navigation.controller_params"


def controller_params(cls: type, config: NavConfig):
    """``config.controller_params`` as dataclass ``cls``; Nav2's dotted critic keys
    (``PathDist.scale``) are read as nested ones.

    Raises:
        ConfigError: an unknown name (with the closest valid one) or a value out of range.
    """
    data: dict = {}
    for key, value in dict(config.controller_params).items():
        data = set_dotted(data, str(key), value, PARAMS_KEY)
    return build(cls, data, PARAMS_KEY)


#: Which child of a drive's seed a controller's noise is drawn from.
_CONTROLLER_STREAM = 4


class _CostmapController:
    """A controller of ``control`` that reads the costmap, as a controller plugin."""

    #: the command check projects these commands over its own horizon
    carrot_distance = math.inf
    params: type
    algorithm: type

    def __init__(self, config: NavConfig, dt: float, seed: int = 0) -> None:
        params = controller_params(self.params, config)
        fields = {f.name for f in dataclasses.fields(params)}
        if "xy_goal_tolerance" in fields and "xy_goal_tolerance" not in config.controller_params:
            # Nav2 sets a controller's goal tolerance to its goal checker's: DWB stops
            # driving inside it, so a wider one would stop the robot short of arrival
            params = dataclasses.replace(params, xy_goal_tolerance=config.goal.xy_goal_tolerance)
        if "seed" in fields and "seed" not in config.controller_params:
            # the controller's noise follows the drive's seed, as every other draw of a run does
            # (its own stream: the simulator and the localiser draw from the same seed)
            stream = np.random.SeedSequence([seed, _CONTROLLER_STREAM]).generate_state(1)[0]
            params = dataclasses.replace(params, seed=int(stream))
        self.follower = self.algorithm(params, dt)

    @classmethod
    def check_params(cls, config: NavConfig) -> None:
        controller_params(cls.params, config)

    def set_costmap(self, view: CostView) -> None:
        self.follower.set_costmap(view)

    def set_path(self, waypoints: np.ndarray) -> None:
        self.follower.set_path(waypoints)

    def compute_command(self, pose: Pose2D, velocity: Twist2D, attempt: int = 0) -> Twist2D | None:
        return self.follower.compute_command(pose, velocity, attempt)


class DWBController(_CostmapController):
    """Nav2's DWB (``control.dwb``): attempt k is the (k+1)-th best trajectory of the step."""

    params, algorithm = DWBConfig, DWB


class MPPIController(_CostmapController):
    """Nav2's MPPI (``control.mppi``): attempt k keeps the arc at 1/2^k the speed."""

    params, algorithm = MPPIConfig, MPPI


ControllerFactory = Any  # (NavConfig, float) -> Controller
CONTROLLERS: Registry[ControllerFactory] = Registry("controller", "tnapf_sim.controllers", check=callable)
CONTROLLERS.register("regulated_pure_pursuit", RegulatedPurePursuitController, aliases=("pure_pursuit",))
CONTROLLERS.register("dwb", DWBController)
CONTROLLERS.register("mppi", MPPIController)


def check_controller_params(config: NavConfig) -> None:
    """Refuse, before anything runs, controller parameters the configured controller does not
    know (a factory with ``check_params(config)`` says; others are checked when made).

    Raises:
        ConfigError: as :func:`controller_params`.
    """
    check = getattr(CONTROLLERS.get(config.controller_plugin), "check_params", None)
    if callable(check):
        check(config)


class GoalCheckerPlugin(Protocol):
    """``stateful`` (optional, false when absent) and ``heading_reached`` (needed when it is true):
    once the position is reached, the navigator asks ``heading_reached`` alone until the path
    changes, as Nav2's stateful SimpleGoalChecker does."""

    def position_reached(self, pose: Pose2D, goal: Pose2D) -> bool: ...

    def reached(self, pose: Pose2D, goal: Pose2D) -> bool: ...


def _simple_goal_checker(config: NavConfig) -> GoalChecker:
    return config.goal


GOAL_CHECKERS: Registry[Any] = Registry("goal checker", "tnapf_sim.goal_checkers", check=callable)
GOAL_CHECKERS.register("simple_goal_checker", _simple_goal_checker)


class SimpleProgressChecker:
    """Nav2's SimpleProgressChecker (see ``nav.config.ProgressCheckerConfig``)."""

    def __init__(self, config: NavConfig) -> None:
        self.config = config.progress_checker
        self.baseline: Pose2D | None = None
        self.since = 0.0

    def reset(self) -> None:
        self.baseline = None

    def check(self, pose: Pose2D, time: float) -> bool:
        """Whether the robot is making progress (False: it has not moved far enough for too long)."""
        if self.baseline is None or pose.distance_to(self.baseline) > self.config.required_movement_radius:
            self.baseline, self.since = pose, time
            return True
        return time - self.since <= self.config.movement_time_allowance


class NoProgressChecker:
    """Following never fails for want of progress."""

    def __init__(self, config: NavConfig) -> None:
        pass

    def reset(self) -> None:
        pass

    def check(self, pose: Pose2D, time: float) -> bool:
        return True


PROGRESS_CHECKERS: Registry[Any] = Registry("progress checker", "tnapf_sim.progress_checkers", check=callable)
PROGRESS_CHECKERS.register("none", NoProgressChecker)
PROGRESS_CHECKERS.register("simple_progress_checker", SimpleProgressChecker)


def make_controller(config: NavConfig, dt: float, seed: int = 0) -> Controller:
    """The configured controller plugin, made for one drive (``seed``: the drive's, given to a
    factory that takes a ``seed`` keyword)."""
    from tnapf_sim.errors import PluginError

    factory = CONTROLLERS.get(config.controller_plugin)
    try:
        takes_seed = "seed" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        takes_seed = False
    controller = factory(config, dt, seed=seed) if takes_seed else factory(config, dt)
    if not isinstance(controller, Controller):
        raise PluginError(
            f"controller {config.controller_plugin!r} made {controller!r}, which lacks set_path(), "
            "compute_command() or carrot_distance"
        )
    return controller


def _checked(what: str, name: str, part, methods: tuple[str, ...]):
    from tnapf_sim.errors import PluginError

    missing = [m for m in methods if not callable(getattr(part, m, None))]
    if missing:
        raise PluginError(f"{what} {name!r} made {part!r}, which has no {', '.join(missing)}()")
    return part


def make_goal_checker(config: NavConfig):
    """The configured goal checker, made for one drive."""
    name = config.goal_checker_plugin
    checker = GOAL_CHECKERS.get(name)(config)
    # a stateful checker is asked for the heading alone once the position is reached
    needs = ("position_reached", "reached")
    if getattr(checker, "stateful", False):
        needs += ("heading_reached",)
    return _checked("goal checker", name, checker, needs)


def make_progress_checker(config: NavConfig):
    """The configured progress checker, made for one drive."""
    name = config.progress_checker_plugin
    checker = PROGRESS_CHECKERS.get(name)(config)
    return _checked("progress checker", name, checker, ("reset", "check"))


def projection_horizon(controller: Controller, command: Twist2D, limit: float) -> float:
    """How long (s) to project ``command``: to the controller's carrot, at most ``limit``."""
    carrot = controller.carrot_distance
    return limit if not math.isfinite(carrot) else min(limit, carrot / abs(command.v))

"""The configuration of everything between the map and the wheels, in Nav2's shape: the costmap,
the planner server's smoothing and timing, the controller (chosen by name), the goal checker, the
behaviours of the recovery sequence (chosen by name, with Nav2's parameter names), the localiser
(chosen by name: :data:`LOCALIZERS`) and the drive's safety settings. Each section is checked
where it is configured: one line naming the key."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from tnapf_sim.config_tree import require_choice, require_count, require_positive
from tnapf_sim.control.collision_monitor import CollisionMonitorConfig
from tnapf_sim.control.goal_checker import GoalChecker
from tnapf_sim.control.pure_pursuit import PurePursuitConfig
from tnapf_sim.errors import PluginError
from tnapf_sim.grid.costmap_config import CostmapConfig
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.localization.amcl import AmclConfig, AmclLocalizer
from tnapf_sim.localization.map_matcher import MapLocalizer, MatcherConfig
from tnapf_sim.plugins import Registry

#: Nav2's default recovery sequence (navigate_to_pose_w_replanning_and_recovery.xml): clear the
#: costmap, spin, wait, back up; tried in turn each time no path is left.
DEFAULT_SEQUENCE = ("clear_costmap", "spin", "wait", "back_up")
#: The drive's localiser when none is named: the figures in docs/navigation.md compare the two.
DEFAULT_LOCALIZER = "scan_matcher"


def _scan_matcher(grid: OccupancyGrid, config: NavConfig, seed: int) -> MapLocalizer:
    return MapLocalizer(grid, config.matcher)


def _amcl(grid: OccupancyGrid, config: NavConfig, seed: int) -> AmclLocalizer:
    return AmclLocalizer(grid, config.amcl, seed=seed, matcher=config.matcher)


#: Localisers by name, each ``factory(grid, config, seed)`` with the map it localises on, the
#: navigation configuration and the drive's seed; what it makes offers what the navigator uses:
#: ``reset(pose, odom)``, ``correct(scan, odom)``, ``predict(odom)``, ``distance_to_map(xs, ys)``,
#: ``relocalize(scan, odom, robot_radius)``, ``lost``, ``rejected_in_a_row``, ``grid`` and the
#: counts ``corrections``, ``rejections``, ``relocalizations``. Entry-point group
#: ``tnapf_sim.localizers``.
LOCALIZERS: Registry[Any] = Registry("localizer", "tnapf_sim.localizers", check=callable)
LOCALIZERS.register("scan_matcher", _scan_matcher)
LOCALIZERS.register("amcl", _amcl)

#: what a localiser must offer the drive and the navigator
LOCALIZER_METHODS = ("reset", "correct", "predict", "distance_to_map", "relocalize")


def make_localizer(config: NavConfig, grid: OccupancyGrid, seed: int = 0):
    """The configured localiser (``config.localizer``), made for one drive on ``grid``.

    Raises:
        PluginError: an unknown name, or a part that lacks what the navigator calls.
    """
    localizer = LOCALIZERS.get(config.localizer)(grid, config, seed)
    missing = [m for m in LOCALIZER_METHODS if not callable(getattr(localizer, m, None))]
    if missing:
        raise PluginError(
            f"localizer {config.localizer!r} made {localizer!r}, which has no {', '.join(missing)}()"
        )
    return localizer


@dataclass(frozen=True)
class SpinConfig:
    """Nav2's Spin behaviour: turn ``spin_dist`` (rad; the default tree's 1.57) on the spot at
    ``rotational_vel`` (rad/s), given up after twice the time that takes plus one second."""

    spin_dist: float = math.pi / 2
    rotational_vel: float = 0.6

    def __post_init__(self) -> None:
        require_positive("navigation.behaviors.spin", self, "spin_dist", "rotational_vel")


@dataclass(frozen=True)
class BackUpConfig:
    """Nav2's BackUp behaviour: reverse ``backup_dist`` (m) at ``backup_speed`` (m/s), stopped
    early by the collision monitor looking behind. Also what the robot does when the monitor or
    the command check stops it."""

    backup_dist: float = 0.15
    backup_speed: float = 0.1

    def __post_init__(self) -> None:
        require_positive("navigation.behaviors.back_up", self, "backup_dist", "backup_speed")


@dataclass(frozen=True)
class WaitConfig:
    """Nav2's Wait behaviour: stand ``wait_duration`` seconds (the default tree's 5)."""

    wait_duration: float = 5.0

    def __post_init__(self) -> None:
        require_positive("navigation.behaviors.wait", self, "wait_duration")


@dataclass(frozen=True)
class ProgressCheckerConfig:
    """Nav2's SimpleProgressChecker: the robot must move ``required_movement_radius`` (m) within
    ``movement_time_allowance`` (s) while following a path, or following has failed (and the
    recovery sequence starts). Nav2's defaults, 0.5 m in 10 s."""

    required_movement_radius: float = 0.5
    movement_time_allowance: float = 10.0

    def __post_init__(self) -> None:
        require_positive(
            "navigation.progress_checker", self, "required_movement_radius", "movement_time_allowance"
        )


@dataclass(frozen=True)
class BehaviorsConfig:
    """The recovery sequence and its behaviours.

    Attributes:
        sequence: behaviour names tried in turn (round robin) each time no path is left; any
            registered behaviour (``nav.behaviors.BEHAVIORS``, entry-point group
            ``tnapf_sim.behaviors``).
        number_of_retries: behaviours a drive may use in all, back-ups after a stop included
            (the RecoveryNode's number_of_retries in Nav2's default tree, 6).
        spin / back_up / wait: the built-in behaviours' parameters.
        params: parameters of behaviours from other packages, by name (passed to their factory).
    """

    sequence: tuple[str, ...] = DEFAULT_SEQUENCE
    number_of_retries: int = 6
    spin: SpinConfig = field(default_factory=SpinConfig)
    back_up: BackUpConfig = field(default_factory=BackUpConfig)
    wait: WaitConfig = field(default_factory=WaitConfig)
    params: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        require_count("navigation.behaviors", self, "number_of_retries", minimum=0)
        if not self.sequence:
            raise ValueError("navigation.behaviors.sequence must name at least one behaviour")


@dataclass(frozen=True)
class NavConfig:
    """Everything between the map and the wheels.

    Attributes:
        costmap: the planning costmap, with Nav2's names (``grid.costmap_config.CostmapConfig``):
            its cell (the paper's 0.1 m), ``footprint_padding`` (the robot's footprint, from the
            robot's configuration, grows by it into the inscribed radius: cells this near an
            obstacle cost 253, so a binary planner, which blocks 253 and 254, sees exactly the
            obstacles grown by it), ``inflation_radius`` and ``cost_scaling_factor`` (how far
            and how fast costmap_2d's inflation costs decay), ``unknown_is_blocked``, and the
            obstacle layer's ranges, explained distance and speckle filter.
        smoothing: "none" or "shortcut" (line-of-sight pruning), applied to every planner alike.
        planning_repeats: timed calls per planner after one warm-up; the median is reported.
        max_drive_time: simulated seconds a drive may take before it is given up.
        controller_plugin: the controller, by registered name (``nav.controllers.CONTROLLERS``,
            entry-point group ``tnapf_sim.controllers``); ``controller`` holds the parameters of
            the built-in regulated pure pursuit, ``controller_params`` those of another plugin.
        goal_checker_plugin / goal: the goal checker by name (``nav.controllers.GOAL_CHECKERS``),
            and the built-in one's tolerances.
        progress_checker_plugin / progress_checker: whether following must make progress
            (``simple_progress_checker``, Nav2's) or not (``none``, the default: the drive's own
            bounds, the collision monitor's back-ups and max_drive_time, end a stuck drive, and
            every figure measured so far was measured so).
        behaviors: the recovery sequence and its behaviours.
        localizer: the drive's localiser by registered name (:data:`LOCALIZERS`): ``scan_matcher``
            (``localization.map_matcher``, the default; its parameters under ``matcher``) or
            ``amcl`` (``localization.amcl``; Nav2's parameters under ``amcl``).
        track_unmapped: keep an obstacle layer of what the scans show beyond the map, and replan
            when it blocks the path (off: the map alone, as before faults existed).
            The collision monitor sees the scans through the costmap's speckle filter too, so
            that lone false returns neither stop the robot nor block the planner.
        monitor_mark_reach: when the collision monitor stops the robot, returns this near (m)
            are marked whether the map explains them or not.
        collision_margin / collision_horizon: each command is projected this long (s; Nav2's
            max_allowed_time_to_collision_up_to_carrot, 1.0) and must keep this far (m) beyond
            the base's radius from the map's obstacles (see ``nav.navigator.Navigator``).
        stale_scan_limit: a drive whose newest scan has been older than the monitor's
            source_timeout for this long (s) ends "sensor_stale".
        relocalize_attempts / relocalize_spin_speed: when the localiser is lost, this many scans
            are tried against the whole map while the robot turns on the spot this fast.
        monitor: the collision monitor's zones; the robot's radius in it is taken from the
            simulated robot (``SimConfig.robot.base_radius``) when a drive starts.
    """

    #: keys of earlier versions -> where each setting is now (``config_tree.build`` says so)
    MOVED: ClassVar[dict[str, str]] = {
        "planning_resolution": "costmap.resolution",
        "inflation_radius": "costmap.footprint_padding (the inscribed radius is the robot's radius plus "
        "it) and costmap.inflation_radius (Nav2's meaning: where inflation costs end)",
        "cost_inflation_radius": "costmap.inflation_radius",
        "cost_scaling_factor": "costmap.cost_scaling_factor",
        "unknown_is_blocked": "costmap.unknown_is_blocked",
        "obstacle_range": "costmap.obstacle_range",
        "raytrace_range": "costmap.raytrace_range",
        "explained_distance": "costmap.explained_distance",
        "speckle_distance": "costmap.speckle_distance",
        "recoveries": "behaviors.sequence",
        "max_recoveries": "behaviors.number_of_retries",
        "backoff_distance": "behaviors.back_up.backup_dist",
        "backoff_speed": "behaviors.back_up.backup_speed",
        "spin_angle": "behaviors.spin.spin_dist",
        "spin_speed": "behaviors.spin.rotational_vel",
        "wait_time": "behaviors.wait.wait_duration",
    }

    costmap: CostmapConfig = field(default_factory=CostmapConfig)
    smoothing: str = "none"
    planning_repeats: int = 5
    max_drive_time: float = 120.0
    controller_plugin: str = "regulated_pure_pursuit"
    controller: PurePursuitConfig = field(default_factory=PurePursuitConfig)
    controller_params: dict = field(default_factory=dict)
    goal_checker_plugin: str = "simple_goal_checker"
    goal: GoalChecker = field(default_factory=GoalChecker)
    progress_checker_plugin: str = "none"
    progress_checker: ProgressCheckerConfig = field(default_factory=ProgressCheckerConfig)
    behaviors: BehaviorsConfig = field(default_factory=BehaviorsConfig)
    track_unmapped: bool = True
    monitor_mark_reach: float = 1.5
    collision_margin: float = 0.02
    collision_horizon: float = 1.0
    relocalize_attempts: int = 20
    stale_scan_limit: float = 5.0
    relocalize_spin_speed: float = 0.4
    localizer: str = DEFAULT_LOCALIZER
    matcher: MatcherConfig = field(default_factory=MatcherConfig)
    amcl: AmclConfig = field(default_factory=AmclConfig)
    monitor: CollisionMonitorConfig = field(default_factory=CollisionMonitorConfig)

    def __post_init__(self) -> None:
        from tnapf_sim.planning.smoothing import SMOOTHING

        require_choice("navigation", self, "smoothing", SMOOTHING)
        require_positive(
            "navigation", self, "max_drive_time", "monitor_mark_reach", "relocalize_spin_speed",
            "collision_margin", "collision_horizon", "stale_scan_limit",
        )  # fmt: skip
        require_count("navigation", self, "planning_repeats", "relocalize_attempts")
        try:
            LOCALIZERS.get(self.localizer)
        except PluginError as exc:
            raise PluginError(f"navigation.localizer: {exc}") from None

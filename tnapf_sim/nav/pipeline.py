"""One navigation run, end to end: map, costmap, plan, localise, drive, measure.

:func:`run_navigation` takes a checked :class:`NavigationRequest` (explicit planners and their
options) and reads as its steps: build (or take) the map, make the cost grid, then for each
planner plan a row (:func:`_plan_row`) and drive it (:func:`_drive_row`). It knows no paper:
the experiments (``tnapf_sim.experiments``) choose the planners, their options and what is
compared with what.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tnapf_sim.errors import ConfigError, MapMismatchError, PlanningError, PluginError, UnknownOptionError
from tnapf_sim.grid.costmap import CostGrid, cells_to_waypoints
from tnapf_sim.grid.costmap_2d import Costmap2D
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.nav import map_store
from tnapf_sim.nav.behaviors import BEHAVIORS
from tnapf_sim.nav.config import NavConfig
from tnapf_sim.nav.controllers import CONTROLLERS, GOAL_CHECKERS, PROGRESS_CHECKERS, check_controller_params
from tnapf_sim.nav.drive import DriveRequest, drive
from tnapf_sim.nav.mapping_run import MappingResult, run_mapping
from tnapf_sim.nav.metrics import CostmapMetrics, MapMetrics, PlannerMetrics, RunMetrics
from tnapf_sim.nav.observers import RunObserver, watches
from tnapf_sim.nav.outcome import DriveOutcome
from tnapf_sim.planning import plan, resolve_options
from tnapf_sim.planning.results import status_of_error
from tnapf_sim.planning.smoothing import smooth
from tnapf_sim.sim import SimConfig
from tnapf_sim.sim.faults import FaultsConfig, check_faults_world
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.slam.quality import map_quality
from tnapf_sim.world import WorldSpec, rasterize_like


@dataclass(frozen=True, eq=False)
class NavigationRequest:
    """One navigation run, whole: the world, the planners with the options each runs with (in
    the order they run), the seed, and the configuration of every part.

    It is checked when made, before anything runs: every planner name and option, the faults
    against the world, and a given map against the world's start and goal.

    Attributes:
        world: the world to map and drive in.
        planners: planner name -> its options (over the planner's defaults), one row each.
        seed: every random draw of the run follows from it.
        grid: a map to plan on instead of mapping (``map_source`` names where it came from).
        navigation / sim / slam: the costmap, controller and drive; the simulator, robot and
            sensors; gmapping-lite.
        faults: sensor, wheel and odometry faults and the events of each drive.

    Raises:
        UnknownPlannerError / UnknownOptionError: a planner or option that is not valid.
        MapMismatchError: a given map does not cover the world's start and goal.
        ConfigError: a fault event the world cannot hold (an unknown door, a kidnap into a wall).
    """

    world: WorldSpec
    planners: Mapping[str, Mapping[str, Any]]
    seed: int = 0
    grid: OccupancyGrid | None = None
    map_source: str = ""
    navigation: NavConfig = field(default_factory=NavConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    slam: GmappingConfig = field(default_factory=GmappingConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)

    def __post_init__(self) -> None:
        if not self.planners:
            raise UnknownOptionError("a navigation run needs at least one planner")
        object.__setattr__(self, "planners", {name: dict(opts) for name, opts in self.planners.items()})
        for name, options in self.planners.items():
            resolve_options(name, options)
        _check_parts(self.navigation, self.sim)
        check_faults_world(self.faults, self.world, self.sim.robot.base_radius)
        if self.grid is not None:
            _check_map_fits(self.grid, self.world, self.map_source or "map")


def _check_parts(nav: NavConfig, sim: SimConfig) -> None:
    """The parts by name and the costmap against the robot, so that a misspelt name or a radius
    that cannot work ends here, named by its key, and not in the first drive.

    Raises:
        PluginError: an unknown plugin; ConfigError: a costmap the drive cannot use.
    """
    parts = [
        ("navigation.controller_plugin", CONTROLLERS, nav.controller_plugin),
        ("navigation.goal_checker_plugin", GOAL_CHECKERS, nav.goal_checker_plugin),
        ("navigation.progress_checker_plugin", PROGRESS_CHECKERS, nav.progress_checker_plugin),
        *(("navigation.behaviors.sequence", BEHAVIORS, name) for name in nav.behaviors.sequence),
    ]
    for key, registry, name in parts:
        try:
            registry.get(name)
        except PluginError as exc:
            raise PluginError(f"{key}: {exc}") from None
    check_controller_params(nav)  # the controller's own parameters, named by their keys
    try:
        nav.costmap.padded(sim.robot.footprint)  # inflation_radius >= the inscribed radius
    except ConfigError as exc:
        raise ConfigError(f"navigation.{exc}") from None
    if "obstacle_layer" not in nav.costmap.plugins:
        raise ConfigError(
            "navigation.costmap.plugins must name obstacle_layer: each drive marks in it what its scans "
            "see beyond the map"
        )


@dataclass
class NavigationRun:
    """One run's figures (``metrics``; ``metrics.to_json()`` is what metrics.json is built on) and
    the arrays behind them, for figures and videos."""

    request: NavigationRequest
    metrics: RunMetrics
    grid: OccupancyGrid
    costmap: OccupancyGrid
    paths: dict[str, np.ndarray] = field(default_factory=dict)
    drives: dict[str, DriveOutcome] = field(default_factory=dict)
    mapping: MappingResult | None = None  # when the map was built in this run
    cost_grid: CostGrid | None = None  # the costmap_2d-style grid the planners ran on

    @property
    def world(self) -> WorldSpec:
        return self.request.world


def _check_map_fits(grid: OccupancyGrid, world: WorldSpec, source: str) -> None:
    for what, pose in (("start", world.start), ("goal", world.goal)):
        r, c = grid.world_to_cell(pose.x, pose.y)
        if not grid.contains(r, c):
            raise MapMismatchError(
                f"{source}: the map does not cover the world's {what} ({pose.x:g}, {pose.y:g}); "
                f"it spans x from {grid.origin[0]:g}, y from {grid.origin[1]:g}, "
                f"{grid.width * grid.resolution:g} x {grid.height * grid.resolution:g} m"
            )
        if grid.occupied[r, c]:
            raise MapMismatchError(f"{source}: the world's {what} lies on an occupied cell of the map")


def plan_and_time(costmap: OccupancyGrid, start, goal, planner: str, repeats: int, **options):
    """One planning result and the median search time of ``repeats`` calls after a warm-up call.

    The search time is the compiled search alone (``PlanResult.search_time_s``), as in Table 1,
    so the Python that checks the input and packs the result does not blur the comparison.
    """
    result = plan(costmap, start, goal, planner=planner, **options)
    times = []
    for _ in range(repeats):
        again = plan(costmap, start, goal, planner=planner, **options)
        times.append(again.search_time_s)
    return result, statistics.median(times)


def run_navigation(request: NavigationRequest, observer: RunObserver | None = None) -> NavigationRun:
    """Map (unless the request gives a map), make the cost grid, then plan and drive with each
    planner in turn. ``observer`` (see :mod:`tnapf_sim.nav.observers`) is told every stage; it
    only looks. Sensor, wheel and odometry faults act from mapping on; events are played in
    each drive, from its start."""
    watch = observer or RunObserver()
    config = request.navigation
    world = request.world
    mapping = None
    grid = request.grid
    if grid is None:
        mapping = _build_map(request, watch)
        grid = mapping.grid
        map_metrics = _built_map_metrics(mapping)
    else:
        map_metrics = _given_map_metrics(grid, world, request.map_source)
    costmap = Costmap2D(grid, request.sim.robot.footprint, config.costmap)
    cost_grid = costmap.cost_grid()
    watch.begin_planning(grid, cost_grid)
    metrics = RunMetrics(
        world=world.name,
        seed=request.seed,
        map=map_metrics,
        costmap=CostmapMetrics(
            resolution=cost_grid.grid.resolution,
            robot_radius_m=request.sim.robot.footprint.circumscribed_radius,
            footprint_padding_m=config.costmap.footprint_padding,
            inscribed_radius_m=costmap.inscribed_radius,
            inflation_radius_m=config.costmap.inflation_radius,
            cost_scaling_factor=config.costmap.cost_scaling_factor,
            unknown_is_blocked=config.costmap.unknown_is_blocked,
            shape=cost_grid.grid.shape,
        ),
        smoothing=config.smoothing,
    )
    run = NavigationRun(request, metrics, grid, cost_grid.grid, mapping=mapping, cost_grid=cost_grid)
    for name, options in request.planners.items():
        entry = PlannerMetrics(planner=name, options=dict(options), overrides={})
        metrics.planners[name] = entry
        watch.stage(f"planning with {name}")
        result = _plan_row(entry, cost_grid, world, config.planning_repeats)
        if result is None or not result.success:
            continue
        _drive_row(run, entry, result, watch)
    return run


def _mapping_key(request: NavigationRequest) -> str | None:
    """What a mapping drive is a function of: the world, the seed, the simulator and sensors, the
    filter and the faults that act while mapping (their events do not: they belong to the drives)."""
    faults = request.faults.without_events() if request.faults is not None else None
    return map_store.mapping_key((request.world, request.seed, request.sim, request.slam, faults))


def _build_map(request: NavigationRequest, watch: RunObserver) -> MappingResult:
    """The run's map. A mapping drive is deterministic in its inputs, so a run that maps the same
    world with the same seed and configuration again (the jobs of a campaign whose faults are
    events, a sweep's planners and options on one seed, a run repeated from its metrics) takes the
    map built before (:mod:`tnapf_sim.nav.map_store`), unless an observer watches the mapping
    drive itself (a run log): the figures are the same either way, the wall time of the mapping is
    the first build's."""
    world = request.world
    watched = any(watches(watch, event) for event in ("on_mapping_step", "on_mapping_scan", "end_mapping"))
    key = _mapping_key(request) if map_store.reuse_enabled() and not watched else None
    kept = map_store.recall(key) if key is not None else None
    if kept is not None:
        mapping, where = kept
        built = "this process built" if where == "process" else f"${map_store.MAP_CACHE_ENV} holds"
        watch.stage(f"mapping {world.name} (seed {request.seed}): the map {built} before")
        return mapping
    mapping = _map_world(request, watch)
    if key is not None:
        map_store.keep(key, mapping)
    return mapping


def _map_world(request: NavigationRequest, watch: RunObserver) -> MappingResult:
    world = request.world
    watch.stage(f"mapping {world.name} (seed {request.seed})")

    def on_step(step) -> None:
        watch.tick(step.time)
        watch.on_mapping_step(step)

    mapping = run_mapping(
        world, seed=request.seed, sim_config=request.sim, slam_config=request.slam, on_step=on_step,
        on_scan=watch.on_mapping_scan, faults=request.faults,
    )  # fmt: skip
    watch.end_mapping(mapping)
    return mapping


def _built_map_metrics(mapping: MappingResult) -> MapMetrics:
    q = mapping.quality
    return MapMetrics(
        source="gmapping-lite",
        resolution=mapping.grid.resolution,
        f1=q["occupied_f1"],
        iou_free=q["iou_free"],
        ate_m=q["ate_m"],
        odometry_ate_m=q["odometry_ate_m"],
        mapping_wall_time_s=mapping.wall_seconds,
        route_finished=mapping.finished,
        mapping_collisions=mapping.collisions,
    )


def _given_map_metrics(grid: OccupancyGrid, world: WorldSpec, source: str) -> MapMetrics:
    truth = rasterize_like(world, grid) if grid.origin[2] == 0.0 else None
    quality = map_quality(grid, truth, truth.world_to_cell(world.start.x, world.start.y)) if truth else {}
    return MapMetrics(
        source=source or "given",
        resolution=grid.resolution,
        f1=quality.get("occupied_f1"),
        iou_free=quality.get("iou_free"),
    )


def _plan_row(entry: PlannerMetrics, cost_grid: CostGrid, world: WorldSpec, repeats: int):
    """Plan and time the row's planner; its figures go into ``entry``. The result, or None when
    the request was refused (start or goal blocked on the costmap, or outside it)."""
    costmap = cost_grid.grid
    start = costmap.world_to_cell(world.start.x, world.start.y)
    goal = costmap.world_to_cell(world.goal.x, world.goal.y)
    try:
        result, median_time = plan_and_time(cost_grid, start, goal, entry.planner, repeats, **entry.options)
    except PlanningError as exc:
        status = status_of_error(exc)
        entry.status = status.value if status else "invalid_request"
        entry.reason = str(exc)
        return None
    entry.success = bool(result.success)
    entry.status = result.status.value
    entry.reason = result.reason
    entry.path_length_cm = 100.0 * result.length_m if result.success else None
    entry.planning_time_s = median_time
    entry.nodes_searched = int(result.nodes_searched)
    entry.nodes_expanded = int(result.nodes_expanded)
    entry.nodes_paper = int(result.nodes_paper)
    entry.straight_steps = result.straight_steps
    entry.diagonal_steps = result.diagonal_steps
    entry.monotone = bool(result.monotone)
    return result


def _drive_row(run: NavigationRun, entry: PlannerMetrics, result, watch: RunObserver) -> None:
    """Smooth the row's path into waypoints and drive it; the drive goes into ``entry`` and ``run``."""
    request = run.request
    config = request.navigation
    world = request.world
    costmap = run.costmap
    cells = smooth(result.points(), costmap.blocked(config.costmap.unknown_is_blocked), config.smoothing)
    waypoints = cells_to_waypoints(costmap, cells, world.start, world.goal)
    entry.waypoints = len(waypoints)
    entry.smoothed_length_cm = 100.0 * float(
        np.sum(np.hypot(*np.diff(costmap.cells_to_world(cells), axis=0).T))
    )
    watch.begin_drive(entry.planner, run.grid, costmap, waypoints, dict(result.details))
    watch.stage(f"driving {entry.planner}'s path", total=config.max_drive_time)
    outcome = drive(
        DriveRequest(
            world=world, grid=run.grid, waypoints=waypoints,
            planner=entry.planner, planner_options=entry.options, config=config, sim_config=request.sim,
            seed=request.seed, faults=request.faults,
        ),
        watch,
    )  # fmt: skip
    watch.end_drive(entry.planner, outcome)
    entry.drive = outcome
    run.paths[entry.planner] = waypoints
    run.drives[entry.planner] = outcome

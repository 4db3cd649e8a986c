"""The whole navigation experiment of the paper's Table 3: map, costmap, plan, localise, drive, measure.

:func:`run_navigation` reads as its steps: check the planners' options, build (or check) the map,
make the cost grid, then for each planner plan a row (:func:`_plan_row`) and drive it
(:func:`_drive_row`).
"""

from __future__ import annotations

import difflib
import statistics
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tnapf_sim.errors import (
    MapMismatchError,
    PlanningError,
    UnknownOptionError,
)
from tnapf_sim.experiments.table3 import (
    BASELINE,
    DEFAULT_PLANNERS,
    PAPER_TABLE3,
    ROW_OPTIONS,
    optimization_pct,
)
from tnapf_sim.grid.costmap import CostGrid, cells_to_waypoints, make_cost_grid
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.nav.mapping_run import MappingResult, run_mapping
from tnapf_sim.nav.metrics import CostmapMetrics, MapMetrics, PlannerMetrics, RunMetrics
from tnapf_sim.nav.navigation import DriveOutcome, NavConfig, drive
from tnapf_sim.nav.observers import RunLog, RunProgress, RunRecorder
from tnapf_sim.planning import plan, resolve_options
from tnapf_sim.planning.base import status_of_error
from tnapf_sim.planning.smoothing import smooth
from tnapf_sim.sim import SimConfig
from tnapf_sim.sim.faults import FaultsConfig, check_faults_world
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.slam.quality import map_quality
from tnapf_sim.world import WorldSpec, rasterize_like


@dataclass
class NavigationRun:
    """One run's figures (``metrics``; ``metrics.to_json()`` is metrics.json) and the arrays
    behind them, for figures and videos."""

    metrics: RunMetrics
    grid: OccupancyGrid
    costmap: OccupancyGrid
    paths: dict[str, np.ndarray] = field(default_factory=dict)
    drives: dict[str, DriveOutcome] = field(default_factory=dict)
    mapping: MappingResult | None = None  # when the map was built in this run
    cost_grid: CostGrid | None = None  # the costmap_2d-style grid the planners ran on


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


def run_navigation(
    world: WorldSpec,
    planners: tuple[str, ...] = DEFAULT_PLANNERS,
    seed: int = 0,
    grid: OccupancyGrid | None = None,
    map_source: str = "",
    config: NavConfig | None = None,
    sim_config: SimConfig | None = None,
    slam_config: GmappingConfig | None = None,
    recorder: RunRecorder | None = None,
    planner_options: Mapping[str, Mapping[str, Any]] | None = None,
    progress: RunProgress | None = None,
    log: RunLog | None = None,
    faults: FaultsConfig | None = None,
) -> NavigationRun:
    """Map (unless ``grid`` is given), then plan and drive with each planner.

    ``log``, if given, follows the whole run (the mapping drive, the maps planned on, each drive),
    as ``logs.McapRunLog`` does; like ``recorder`` and ``progress`` it only looks.

    ``faults`` (see :mod:`tnapf_sim.sim.faults`): sensor, wheel and odometry faults act from
    mapping on; events are played in each drive, from its start.

    ``progress``, if given, is told each stage (``progress.stage(text)``) and the simulated time
    within it (``progress.tick(seconds)``); it only looks, like ``recorder``.

    ``planner_options`` maps a planner name to options that override its defaults (the paper's
    settings, and :data:`ROW_OPTIONS`), e.g. ``{"tnapf": {"heuristic": "octile"}}``; each
    planner's entry records what it ran with (``options``) and what was overridden
    (``overrides``).

    Raises:
        UnknownPlannerError: a planner name is not registered.
        UnknownOptionError: an option is not the planner's, or its value is not valid.
        MapMismatchError: a given map does not cover the world's start and goal.
        ConfigError: a fault event the world cannot hold (an unknown door, a kidnap into a wall).
    """
    config = config or NavConfig()
    sim_config = sim_config or SimConfig()
    faults = faults or FaultsConfig()
    check_faults_world(faults, world, sim_config.robot.base_radius)
    overrides = _checked_overrides(planners, planner_options or {})
    mapping = None
    if grid is None:
        mapping = _build_map(world, seed, sim_config, slam_config, progress, log, faults)
        grid = mapping.grid
        map_metrics = _built_map_metrics(mapping)
    else:
        map_metrics = _given_map_metrics(grid, world, map_source)
    cost_grid = make_cost_grid(
        grid,
        config.planning_resolution,
        inscribed_radius=config.inflation_radius,
        inflation_radius=max(config.cost_inflation_radius, config.inflation_radius),
        cost_scaling_factor=config.cost_scaling_factor,
        unknown_is_blocked=config.unknown_is_blocked,
    )
    if log is not None:
        log.begin_planning(grid, cost_grid)
    metrics = RunMetrics(
        world=world.name,
        seed=seed,
        map=map_metrics,
        costmap=CostmapMetrics(
            resolution=cost_grid.grid.resolution,
            inflation_radius_m=config.inflation_radius,
            cost_inflation_radius_m=cost_grid.inflation_radius,
            cost_scaling_factor=cost_grid.cost_scaling_factor,
            unknown_is_blocked=config.unknown_is_blocked,
            shape=cost_grid.grid.shape,
        ),
        smoothing=config.smoothing,
        paper=PAPER_TABLE3,
    )
    run = NavigationRun(metrics, grid, cost_grid.grid, mapping=mapping, cost_grid=cost_grid)
    for name in planners:
        options = {**ROW_OPTIONS.get(name, {}), **overrides.get(name, {})}
        entry = PlannerMetrics(planner=name, options=options, overrides=overrides.get(name, {}))
        metrics.planners[name] = entry
        if progress is not None:
            progress.stage(f"planning with {name}")
        result = _plan_row(entry, cost_grid, world, config.planning_repeats)
        if result is None or not result.success:
            continue
        watchers = [w for w in (recorder, log) if w is not None]
        _drive_row(run, entry, result, world, config, sim_config, seed, watchers, progress, faults)
    if BASELINE in metrics.planners and "tnapf" in metrics.planners:
        metrics.optimization_pct = optimization_pct(
            metrics.planners[BASELINE].to_json(), metrics.planners["tnapf"].to_json()
        )
    if progress is not None:
        progress.close()
    return run


def _checked_overrides(
    planners: tuple[str, ...], planner_options: Mapping[str, Mapping[str, Any]]
) -> dict[str, dict[str, Any]]:
    """The per-planner overrides, checked before anything runs: unknown names and bad options
    raise here, before mapping, with the closest valid name."""
    overrides = {name: dict(opts) for name, opts in planner_options.items()}
    for name in overrides:
        if name not in planners:
            hint = difflib.get_close_matches(name, planners, n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            raise UnknownOptionError(
                f"options given for planner {name!r}, which is not run "
                f"(planners: {', '.join(planners)}){extra}"
            )
    for name in planners:
        resolve_options(name, {**ROW_OPTIONS.get(name, {}), **overrides.get(name, {})})
    return overrides


def _build_map(world, seed, sim_config, slam_config, progress, log, faults) -> MappingResult:
    looks = []
    if progress is not None:
        progress.stage(f"mapping {world.name} (seed {seed})")
        looks.append(lambda step: progress.tick(step.time))
    if log is not None:
        looks.append(log.on_mapping_step)

    def on_step(step, _looks=tuple(looks)):
        for look in _looks:
            look(step)

    mapping = run_mapping(
        world, seed=seed, sim_config=sim_config, slam_config=slam_config, on_step=on_step if looks else None,
        on_scan=log.on_mapping_scan if log is not None else None, faults=faults,
    )  # fmt: skip
    if log is not None:
        log.end_mapping(mapping)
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
    )


def _given_map_metrics(grid: OccupancyGrid, world: WorldSpec, source: str) -> MapMetrics:
    _check_map_fits(grid, world, source or "map")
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


def _drive_row(run, entry, result, world, config, sim_config, seed, watchers, progress, faults) -> None:
    """Smooth the row's path into waypoints and drive it; the drive goes into ``entry`` and ``run``."""
    costmap = run.costmap
    cells = smooth(result.points(), costmap.blocked(config.unknown_is_blocked), config.smoothing)
    waypoints = cells_to_waypoints(costmap, cells, world.start, world.goal)
    entry.waypoints = len(waypoints)
    entry.smoothed_length_cm = 100.0 * float(
        np.sum(np.hypot(*np.diff(costmap.cells_to_world(cells), axis=0).T))
    )
    observers = []
    for watcher in watchers:  # the video recorder, the run log
        watcher.begin_drive(entry.planner, run.grid, costmap, waypoints, dict(result.details))
        observers.append(watcher.on_step)
    if progress is not None:
        progress.stage(f"driving {entry.planner}'s path", total=config.max_drive_time)
        observers.append(lambda sim, *_: progress.tick(sim.time))

    def observer(*step, _observers=tuple(observers)):
        for look in _observers:
            look(*step)

    outcome = drive(
        world,
        run.grid,
        costmap,
        waypoints,
        entry.planner,
        entry.options,
        config,
        sim_config,
        seed,
        observer if observers else None,
        run.cost_grid.costs,
        faults,
    )
    entry.drive = outcome
    run.paths[entry.planner] = waypoints
    run.drives[entry.planner] = outcome

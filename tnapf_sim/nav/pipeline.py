"""The whole navigation experiment of the paper's Table 3: map, costmap, plan, localise, drive, measure."""

from __future__ import annotations

import difflib
import statistics
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tnapf_sim.errors import (
    PlanningError,
    TnapfError,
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
from tnapf_sim.nav.mapping_run import run_mapping
from tnapf_sim.nav.navigation import DriveOutcome, NavConfig, drive
from tnapf_sim.nav.observers import RunProgress, RunRecorder
from tnapf_sim.planning import plan, resolve_options
from tnapf_sim.planning.base import status_of_error
from tnapf_sim.planning.smoothing import smooth
from tnapf_sim.sim import SimConfig
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.slam.quality import map_quality
from tnapf_sim.world import WorldSpec, rasterize_like


class MapMismatchError(TnapfError, ValueError):
    """A loaded map does not cover the world it is used in."""


@dataclass
class NavigationRun:
    """One run's figures (``metrics``) and the arrays behind them, for figures and videos."""

    metrics: dict
    grid: OccupancyGrid
    costmap: OccupancyGrid
    paths: dict[str, np.ndarray] = field(default_factory=dict)
    drives: dict[str, DriveOutcome] = field(default_factory=dict)
    mapping: object | None = None  # the MappingResult when the map was built in this run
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
) -> NavigationRun:
    """Map (unless ``grid`` is given), then plan and drive with each planner; every figure in one dict.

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
    """
    config = config or NavConfig()
    sim_config = sim_config or SimConfig()
    overrides = {name: dict(opts) for name, opts in (planner_options or {}).items()}
    for name in overrides:
        if name not in planners:
            hint = difflib.get_close_matches(name, planners, n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            raise UnknownOptionError(
                f"options given for planner {name!r}, which is not run "
                f"(planners: {', '.join(planners)}){extra}"
            )
    for name in planners:
        # Unknown names and bad options raise here, before mapping, with the closest valid name.
        resolve_options(name, {**ROW_OPTIONS.get(name, {}), **overrides.get(name, {})})
    mapping = None
    if grid is None:
        on_step = None
        if progress is not None:
            progress.stage(f"mapping {world.name} (seed {seed})")
            on_step = lambda step: progress.tick(step.time)  # noqa: E731
        mapping = run_mapping(
            world, seed=seed, sim_config=sim_config, slam_config=slam_config, on_step=on_step
        )
        grid = mapping.grid
        map_info = {
            "source": "gmapping-lite",
            "resolution": grid.resolution,
            "f1": mapping.quality["occupied_f1"],
            "iou_free": mapping.quality["iou_free"],
            "ate_m": mapping.quality["ate_m"],
            "odometry_ate_m": mapping.quality["odometry_ate_m"],
            "mapping_wall_time_s": mapping.wall_seconds,
        }
    else:
        _check_map_fits(grid, world, map_source or "map")
        truth = rasterize_like(world, grid) if grid.origin[2] == 0.0 else None
        quality = map_quality(grid, truth, truth.world_to_cell(world.start.x, world.start.y)) if truth else {}
        map_info = {
            "source": map_source or "given",
            "resolution": grid.resolution,
            "f1": quality.get("occupied_f1"),
            "iou_free": quality.get("iou_free"),
            "ate_m": None,
        }
    cost_grid = make_cost_grid(
        grid,
        config.planning_resolution,
        inscribed_radius=config.inflation_radius,
        inflation_radius=max(config.cost_inflation_radius, config.inflation_radius),
        cost_scaling_factor=config.cost_scaling_factor,
        unknown_is_blocked=config.unknown_is_blocked,
    )
    costmap = cost_grid.grid
    blocked = costmap.blocked(config.unknown_is_blocked)
    start = costmap.world_to_cell(world.start.x, world.start.y)
    goal = costmap.world_to_cell(world.goal.x, world.goal.y)
    metrics: dict = {
        "world": world.name,
        "seed": seed,
        "map": map_info,
        "costmap": {
            "resolution": costmap.resolution,
            "inflation_radius_m": config.inflation_radius,
            "cost_inflation_radius_m": cost_grid.inflation_radius,
            "cost_scaling_factor": cost_grid.cost_scaling_factor,
            "unknown_is_blocked": config.unknown_is_blocked,
            "shape": list(costmap.shape),
        },
        "smoothing": config.smoothing,
        "planners": {},
    }
    run = NavigationRun(metrics, grid, costmap, mapping=mapping, cost_grid=cost_grid)
    for name in planners:
        options = {**ROW_OPTIONS.get(name, {}), **overrides.get(name, {})}
        entry: dict = {"planner": name, "options": options, "overrides": overrides.get(name, {})}
        if progress is not None:
            progress.stage(f"planning with {name}")
        try:
            result, median_time = plan_and_time(
                cost_grid, start, goal, name, config.planning_repeats, **options
            )
        except PlanningError as exc:  # start or goal blocked on the costmap, outside it...
            status = status_of_error(exc)
            entry.update(success=False, status=status.value if status else "invalid_request", reason=str(exc),
                         path_length_cm=None, planning_time_s=None, nodes_searched=None,
                         nodes_paper=None, drive=None)  # fmt: skip
            metrics["planners"][name] = entry
            continue
        entry.update(
            success=bool(result.success),
            status=result.status.value,
            reason=result.reason,
            path_length_cm=100.0 * result.length_m if result.success else None,
            planning_time_s=median_time,
            nodes_searched=int(result.nodes_searched),
            nodes_expanded=int(result.nodes_expanded),
            nodes_paper=int(result.nodes_paper),
            straight_steps=result.straight_steps,
            diagonal_steps=result.diagonal_steps,
            monotone=bool(result.monotone),
        )
        if not result.success:
            entry["drive"] = None
            metrics["planners"][name] = entry
            continue
        cells = smooth(result.points(), blocked, config.smoothing)
        waypoints = cells_to_waypoints(costmap, cells, world.start, world.goal)
        entry["waypoints"] = len(waypoints)
        entry["smoothed_length_cm"] = 100.0 * float(
            np.sum(np.hypot(*np.diff(costmap.cells_to_world(cells), axis=0).T))
        )
        observers = []
        if recorder is not None:
            recorder.begin_drive(name, grid, costmap, waypoints, dict(result.details))
            observers.append(recorder.on_step)
        if progress is not None:
            progress.stage(f"driving {name}'s path", total=config.max_drive_time)
            observers.append(lambda sim, *_: progress.tick(sim.time))

        def observer(*step, _observers=tuple(observers)):
            for look in _observers:
                look(*step)

        outcome = drive(
            world,
            grid,
            costmap,
            waypoints,
            name,
            options,
            config,
            sim_config,
            seed,
            observer if observers else None,
            cost_grid.costs,
        )
        entry["drive"] = outcome.metrics()
        run.paths[name] = waypoints
        run.drives[name] = outcome
        metrics["planners"][name] = entry
    if BASELINE in metrics["planners"] and "tnapf" in metrics["planners"]:
        metrics["optimization_pct"] = optimization_pct(
            metrics["planners"][BASELINE], metrics["planners"]["tnapf"]
        )
    metrics["paper"] = PAPER_TABLE3
    if progress is not None:
        progress.close()
    return run

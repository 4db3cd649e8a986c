"""A mapping run: the operator drives the world's mapping route while gmapping-lite builds the map.

The filter sees only what the robot's sensors report (wheel odometry and lidar scans); ground truth
is recorded beside it for judging the result, never handed to it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from tnapf_sim.errors import TnapfError
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.nav.scripted import drive_route
from tnapf_sim.sim import ScanRecord, SimConfig, SimStep, Simulation
from tnapf_sim.sim.faults import FaultsConfig
from tnapf_sim.slam import GmappingConfig, GmappingLite, MapExtent
from tnapf_sim.slam.quality import ate_rmse, map_quality
from tnapf_sim.world import WorldSpec, rasterize_like

#: How far beyond the world's bounds the map reaches (m), as one would set gmapping's xmin... .
MAP_MARGIN = 1.0


@dataclass(frozen=True)
class MappingResult:
    """Everything a mapping run produced.

    Attributes:
        grid: the published trinary map.
        truth: the ground-truth raster on the same cells.
        quality: map and trajectory figures (see :func:`tnapf_sim.slam.quality.map_quality`).
        estimate / odometry / truth_poses: ``(n, 3)`` poses at each scan the map was built from:
            the best particle's trajectory, raw wheel odometry and ground truth.
        times: the simulated time (s) of each of those scans.
        update_seconds: wall time of each gated filter update.
        sim_seconds / wall_seconds: simulated and wall time of the whole run.
        finished: whether the operator reached the end of the route.
    """

    grid: OccupancyGrid
    truth: OccupancyGrid
    quality: dict
    estimate: np.ndarray
    odometry: np.ndarray
    truth_poses: np.ndarray
    times: np.ndarray
    update_seconds: tuple[float, ...] = field(repr=False)
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    finished: bool = False
    collisions: int = 0


def run_mapping(
    world: WorldSpec,
    seed: int = 0,
    sim_config: SimConfig | None = None,
    slam_config: GmappingConfig | None = None,
    max_time: float = 900.0,
    on_step: Callable[[SimStep], None] | None = None,
    on_scan: Callable[[ScanRecord], None] | None = None,
    faults: FaultsConfig | None = None,
) -> MappingResult:
    """Drive ``world.mapping_route`` and build its map; bounded by ``max_time`` simulated seconds.

    ``on_step`` sees every control step, ``on_scan`` every scan the filter is given (the first,
    taken before the robot moves, included), with the odometry it was taken at.

    ``faults``' sensor, wheel and odometry faults act during mapping too; their events do not
    (they belong to the navigation drives), nor do slip patches placed ``on_path``.
    """
    if not world.mapping_route:
        raise TnapfError(f"{world.source or world.name}: the world has no mapping_route to drive")
    sim_config = sim_config or SimConfig()
    slam_config = slam_config or GmappingConfig()
    wall0 = time.perf_counter()
    b = world.bounds
    extent = MapExtent(b.xmin - MAP_MARGIN, b.ymin - MAP_MARGIN, b.xmax + MAP_MARGIN, b.ymax + MAP_MARGIN)
    # the filter's draws come from a third child of the run's seed; the sensors own the first two
    slam_rng_seed = np.random.SeedSequence(seed).spawn(3)[2]
    faults = faults.without_events() if faults is not None else None
    with Simulation(world, sim_config, seed=seed, faults=faults) as sim:
        first = sim.last_scan
        slam = GmappingLite(slam_config, extent, first.odom_pose, seed=slam_rng_seed)
        odometry, truth_poses, times, update_seconds = [], [], [], []

        def feed(record) -> None:
            if on_scan is not None:
                on_scan(record)
            t0 = time.perf_counter()
            info = slam.process(record.scan, record.odom_pose)
            if info.updated:
                if len(odometry):  # the first scan is not an update, just the start
                    update_seconds.append(time.perf_counter() - t0)
                odometry.append(record.odom_pose.as_array())
                truth_poses.append(record.true_pose.as_array())
                times.append(record.scan.time)

        feed(first)

        def step_callback(step: SimStep) -> None:
            for record in step.scans:
                feed(record)
            if on_step is not None:
                on_step(step)

        log = drive_route(sim, world.mapping_route, max_time=max_time, on_step=step_callback)
        sim_seconds = sim.time
        collisions = len(sim.collisions)
    grid = slam.publish()
    truth = rasterize_like(world, grid)
    estimate = slam.trajectory()
    odo = np.array(odometry)
    true_arr = np.array(truth_poses)
    quality = map_quality(grid, truth, truth.world_to_cell(world.start.x, world.start.y))
    quality.update(
        {
            "ate_m": ate_rmse(estimate, true_arr),
            "odometry_ate_m": ate_rmse(odo, true_arr),
            "updates": slam.updates,
            "resamples": slam.resamples,
            "final_error_m": float(np.hypot(*(estimate[-1, :2] - true_arr[-1, :2]))),
            "odometry_final_error_m": float(np.hypot(*(odo[-1, :2] - true_arr[-1, :2]))),
        }
    )
    return MappingResult(
        grid=grid,
        truth=truth,
        quality=quality,
        estimate=estimate,
        odometry=odo,
        truth_poses=true_arr,
        times=np.array(times),
        update_seconds=tuple(update_seconds),
        sim_seconds=sim_seconds,
        wall_seconds=time.perf_counter() - wall0,
        finished=log.finished,
        collisions=collisions,
    )

"""The figures of one mapping run, as ``tnapf-sim mapping`` writes them to quality.json."""

from __future__ import annotations

import statistics
from dataclasses import asdict


def mapping_report(world, seed: int, result, slam_config, odometry_noise: float) -> dict:
    """What a mapping run did and how good its map is (``result``: a nav.mapping_run.MappingResult).

    ``update_ms_median`` is None when the route triggered no filter update (the robot never moved
    far enough), so that a printout has to say so instead of formatting a number.
    """
    return {
        "world": world.name,
        "seed": seed,
        "resolution": result.grid.resolution,
        "origin": list(result.grid.origin),
        "shape": list(result.grid.shape),
        "route_finished": result.finished,
        "collisions": result.collisions,
        "sim_time_s": result.sim_seconds,
        "wall_time_s": result.wall_seconds,
        "update_ms_median": 1e3 * statistics.median(result.update_seconds) if result.update_seconds else None,
        "quality": result.quality,
        "gmapping": asdict(slam_config),
        "odometry_noise_scale": odometry_noise,
    }

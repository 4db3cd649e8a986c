"""A navigation run's figures as typed records; ``to_json()`` gives what metrics.json holds.

The records are what the pipeline builds and what code reads; the JSON form is what is written,
compared with the golden file, summarised over seeds and read back by ``--config metrics.json``.
Its keys are the records' field names, so the two cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Protocol


class _ToJson(Protocol):
    def to_json(self) -> dict[str, Any]: ...


def _plain(value: Any) -> Any:
    if hasattr(value, "to_json"):
        return value.to_json()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _record_json(record: Any) -> dict[str, Any]:
    return {f.name: _plain(getattr(record, f.name)) for f in fields(record)}


@dataclass(frozen=True)
class MapMetrics:
    """The map the run planned on and how good it is against the world's ground truth.

    Attributes:
        source: "gmapping-lite" when built in the run, else the map file (or "given").
        resolution: cell size (m).
        f1 / iou_free: occupied-cell F1 and free-cell IoU against the rasterised world (None when
            the map cannot be compared, e.g. a rotated map).
        ate_m / odometry_ate_m: the mapping drive's absolute trajectory error (RMSE, m) of the SLAM
            estimate and of raw odometry; None for a given map.
        mapping_wall_time_s: wall time of the mapping drive; None for a given map. A map the
            process built before for the same mapping (see ``nav.pipeline``) keeps its build's.
        route_finished / mapping_collisions: whether the mapping drive reached the end of the
            world's mapping route (it stops at its time bound or when the robot stalls against
            something), and how many contacts it had; None for a given map.
    """

    source: str
    resolution: float
    f1: float | None = None
    iou_free: float | None = None
    ate_m: float | None = None
    odometry_ate_m: float | None = None
    mapping_wall_time_s: float | None = None
    route_finished: bool | None = None
    mapping_collisions: int | None = None

    def to_json(self) -> dict[str, Any]:
        return _record_json(self)


@dataclass(frozen=True)
class CostmapMetrics:
    """The costmap the planners ran on, in Nav2's terms (``shape`` is rows, columns): the robot's
    radius (its footprint's circumscribed one), the padding, the inscribed radius they give (the
    obstacles as the binary planners see them grown), and how far inflation costs reach."""

    resolution: float
    robot_radius_m: float
    footprint_padding_m: float
    inscribed_radius_m: float
    inflation_radius_m: float
    cost_scaling_factor: float
    unknown_is_blocked: bool
    shape: tuple[int, int]

    def to_json(self) -> dict[str, Any]:
        return _record_json(self)


@dataclass
class PlannerMetrics:
    """One planner's row: its plan's figures and, when it found a path, its drive.

    ``status`` is a :class:`~tnapf_sim.planning.results.PlanStatus` value ("invalid_request" when the
    request itself was refused without a status); ``reason`` says why in words. The step, node and
    path figures are None when the planner did not run or found no path.
    """

    planner: str
    options: dict[str, Any]
    overrides: dict[str, Any] = field(default_factory=dict)  # what the experiment changed from its defaults
    success: bool = False
    status: str = "invalid_request"
    reason: str = ""
    path_length_cm: float | None = None
    planning_time_s: float | None = None
    nodes_searched: int | None = None
    nodes_expanded: int | None = None
    nodes_paper: int | None = None
    straight_steps: int | None = None
    diagonal_steps: int | None = None
    monotone: bool | None = None
    waypoints: int | None = None
    smoothed_length_cm: float | None = None
    drive: _ToJson | None = None  # the DriveOutcome

    def to_json(self) -> dict[str, Any]:
        return _record_json(self)


@dataclass
class RunMetrics:
    """Every figure of one run (one world, one seed): the map, the costmap and a row per planner."""

    world: str
    seed: int
    map: MapMetrics
    costmap: CostmapMetrics
    smoothing: str
    planners: dict[str, PlannerMetrics] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return _record_json(self)

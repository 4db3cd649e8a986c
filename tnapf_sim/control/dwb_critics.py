"""DWB's default critics (dwb_critics), scoring a batch of trajectories at once.

Each critic gives every trajectory a raw score and may refuse it (Nav2's IllegalTrajectory); the
planner sums ``scale`` x raw score in the critics' order. The map-grid critics (PathDist,
GoalDist, PathAlign, GoalAlign) score on a grid over the local costmap holding, per cell, the
Manhattan distance in cells to the nearest cell of the path (or of the local goal); Nav2 fills it
with a breadth-first queue ordered by Euclidean distance, here one Euclidean distance transform
gives each cell its nearest source, whose Manhattan distance is kept (ties may pick another
source than Nav2's queue). Their scales are multiplied by half the costmap's resolution, as
Nav2's MapGridCritic::getScale does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from tnapf_sim.config_tree import require_choice, require_non_negative
from tnapf_sim.control.cost_view import INSCRIBED_INFLATED_OBSTACLE, NO_INFORMATION, CostView
from tnapf_sim.control.dwb_state import RotateToGoalState, angle_diff
from tnapf_sim.types import Pose2D

#: Nav2's default critic list (nav2_params.yaml), in scoring order
CRITIC_NAMES = (
    "RotateToGoal", "Oscillation", "BaseObstacle", "GoalAlign", "PathAlign", "PathDist", "GoalDist",
)  # fmt: skip
#: the critics scoring on a distance grid: Nav2 scales them by half the costmap's resolution
MAP_GRID_CRITICS = ("GoalAlign", "PathAlign", "PathDist", "GoalDist")
AGGREGATIONS = ("last", "sum", "product")
_WHERE = "navigation.controller_params"


@dataclass(frozen=True)
class BaseObstacleParams:
    """BaseObstacle: the cost under the trajectory's last pose (``sum_scores``: summed over its
    poses); a pose on a lethal, inscribed or unknown cell refuses it."""

    scale: float = 0.02
    sum_scores: bool = False

    def __post_init__(self) -> None:
        require_non_negative(f"{_WHERE}.BaseObstacle", self, "scale")


@dataclass(frozen=True)
class DistParams:
    """PathDist / GoalDist: cells from the last pose to the path / the local goal."""

    scale: float = 32.0
    aggregation_type: str = "last"

    def __post_init__(self) -> None:
        where = f"{_WHERE}.{type(self).__name__.removesuffix('Params')}"
        require_non_negative(where, self, "scale")
        require_choice(where, self, "aggregation_type", AGGREGATIONS)


@dataclass(frozen=True)
class AlignParams:
    """PathAlign / GoalAlign: as PathDist / GoalDist for a point ``forward_point_distance`` (m)
    ahead of the last pose (Nav2's file: 0.1; the code's own default 0.325)."""

    scale: float = 32.0
    forward_point_distance: float = 0.1
    aggregation_type: str = "last"

    def __post_init__(self) -> None:
        where = f"{_WHERE}.{type(self).__name__.removesuffix('Params')}"
        require_non_negative(where, self, "scale", "forward_point_distance")
        require_choice(where, self, "aggregation_type", AGGREGATIONS)


@dataclass(frozen=True)
class RotateToGoalParams:
    """RotateToGoal: near the goal, slow down (``slowing_factor`` x speed^2), then only rotate,
    scored by the yaw left to the goal's at the end (``lookahead_time`` >= 0: that far in)."""

    scale: float = 32.0
    slowing_factor: float = 5.0
    lookahead_time: float = -1.0

    def __post_init__(self) -> None:
        require_non_negative(f"{_WHERE}.RotateToGoal", self, "scale", "slowing_factor")


@dataclass(frozen=True)
class OscillationParams:
    """Oscillation: a command whose sign flips back is refused until the robot has moved
    ``oscillation_reset_dist`` (m) or turned ``oscillation_reset_angle`` (rad), or
    ``oscillation_reset_time`` (s, < 0: never) has passed, since the flip. The turn rate's sign
    counts only while |vx| <= ``x_only_threshold``."""

    scale: float = 1.0
    oscillation_reset_dist: float = 0.05
    oscillation_reset_angle: float = 0.2
    oscillation_reset_time: float = -1.0
    x_only_threshold: float = 0.05

    def __post_init__(self) -> None:
        require_non_negative(f"{_WHERE}.Oscillation", self, "scale")


@dataclass(frozen=True)
class PathDistParams(DistParams):
    """PathDist (Nav2's file: scale 32)."""


@dataclass(frozen=True)
class GoalDistParams(DistParams):
    """GoalDist (Nav2's file: scale 24)."""

    scale: float = 24.0


@dataclass(frozen=True)
class PathAlignParams(AlignParams):
    """PathAlign (Nav2's file: scale 32, forward_point_distance 0.1)."""


@dataclass(frozen=True)
class GoalAlignParams(AlignParams):
    """GoalAlign (Nav2's file: scale 24, forward_point_distance 0.1)."""

    scale: float = 24.0


def manhattan_to_nearest(shape: tuple[int, int], rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Per cell, the Manhattan distance (cells) to its Euclidean-nearest source cell; without
    sources every cell is unreachable (cell count + 1, MapGridCritic's unreachable score)."""
    if len(rows) == 0:
        return np.full(shape, float(shape[0] * shape[1] + 1))
    free = np.ones(shape, bool)
    free[rows, cols] = False
    _, (near_r, near_c) = ndimage.distance_transform_edt(free, return_indices=True)
    grid_r, grid_c = np.indices(shape)
    return (np.abs(near_r - grid_r) + np.abs(near_c - grid_c)).astype(float)


@dataclass(eq=False)
class LocalProblem:
    """The local costmap (a window of the drive's costmap around the robot), the pruned path on
    it and the global goal; the critics' grids are made on first use."""

    local: CostView
    path: np.ndarray
    goal: np.ndarray
    _grids: dict | None = None
    _cells: tuple | None = None

    def pose_cells(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows, columns of the trajectories' poses on the local costmap, and whether each
        trajectory stays on it (found once for every critic)."""
        if self._cells is None or self._cells[0] is not poses:
            rows, cols, inside = self.local.cells(poses[..., 0], poses[..., 1])
            self._cells = (poses, rows, cols, np.all(inside, axis=1))
        return self._cells[1:]

    @classmethod
    def around(cls, view: CostView, pose: Pose2D, cfg, path: np.ndarray, goal) -> LocalProblem:
        """The problem on the local costmap (``cfg.local_costmap_size`` around the robot, at
        ``cfg.local_costmap_resolution``)."""
        local = view.window(pose.x, pose.y, cfg.local_costmap_size, cfg.local_costmap_resolution)
        return cls(local, np.asarray(path, float).reshape(-1, 2), np.asarray(goal, float))

    @property
    def unreachable(self) -> float:
        h, w = self.local.shape
        return float(h * w + 1)

    def _on_costmap_run(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cells of the first unbroken run of ``points`` on the local costmap and not unknown."""
        rows, cols, inside = self.local.cells(points[:, 0], points[:, 1])
        ok = inside & (self.local.costs[rows, cols] != NO_INFORMATION)
        if not ok.any():
            return rows[:0], cols[:0]
        first = int(np.argmax(ok))
        stop = first + (int(np.argmin(ok[first:])) if not ok[first:].all() else len(ok) - first)
        return rows[first:stop], cols[first:stop]

    def grid(self, kind: str, forward: float = 0.0, pose: Pose2D | None = None) -> np.ndarray:
        """``path``: distances to the path's cells; ``goal``: to the local goal's cell (the last
        path point on the local costmap; GoalAlign first moves the path's last point
        ``forward`` m further, away from the robot towards the goal)."""
        key = (kind, forward if kind == "goal" else 0.0)
        self._grids = self._grids or {}
        if key not in self._grids:
            points = self.path
            if kind == "goal" and forward > 0 and pose is not None:
                angle = math.atan2(self.goal[1] - pose.y, self.goal[0] - pose.x)
                points = points.copy()
                points[-1] += forward * np.array([math.cos(angle), math.sin(angle)])
            rows, cols = self._on_costmap_run(points)
            if kind == "goal":
                rows, cols = rows[-1:], cols[-1:]
            self._grids[key] = manhattan_to_nearest(self.local.shape, rows, cols)
        return self._grids[key]


def _real_poses(poses: np.ndarray, steps: np.ndarray, include_last: bool) -> np.ndarray:
    """How many times each column counts as a pose of its trajectory (the padding none, the last
    pose twice when the generator repeats it): what a summed score weighs by."""
    weight = (np.arange(poses.shape[1]) <= steps[:, None]).astype(float)
    if include_last:
        weight[np.arange(len(steps)), steps] += 1.0
    return weight


def _aggregate(values: np.ndarray, weight, how: str) -> np.ndarray:
    if how == "last":
        return values[:, -1]
    w = weight()
    if how == "sum":
        return np.sum(values * w, axis=1)
    return np.prod(np.where(w > 0, values**w, 1.0), axis=1)


# Padding repeats a trajectory's last pose, so a check over every column is a check over its poses.


def _map_grid(problem, grid, poses, xy, weight, how, stop_on_failure) -> tuple[np.ndarray, np.ndarray]:
    """MapGridCritic::scoreTrajectory on ``grid`` for points ``xy`` (N, P, 2); ``xy`` is None for
    the trajectories' own poses."""
    if xy is None:
        rows, cols, ok = problem.pose_cells(poses)
        ok = ok.copy()
    else:
        if not stop_on_failure and how == "last":
            xy = xy[:, -1:]
        rows, cols, inside = problem.local.cells(xy[..., 0], xy[..., 1])
        ok = np.all(inside, axis=1)
    if stop_on_failure and grid.max() >= grid.size:
        ok[:] = False  # no path cell on the local costmap: every cell is unreachable
    if how == "last":
        return grid[rows[:, -1], cols[:, -1]], ok
    return _aggregate(grid[rows, cols], weight, how), ok


def _forward(poses: np.ndarray, distance: float) -> np.ndarray:
    return poses[..., :2] + distance * np.stack((np.cos(poses[..., 2]), np.sin(poses[..., 2])), axis=-1)


def _base_obstacle(problem, poses, weight, params) -> tuple[np.ndarray, np.ndarray]:
    rows, cols, inside = problem.pose_cells(poses)
    costs = problem.local.costs[rows, cols]
    ok = inside & np.all(costs < INSCRIBED_INFLATED_OBSTACLE, axis=1)
    costs = costs.astype(float)
    return (np.sum(costs * weight(), axis=1) if params.sum_scores else costs[:, -1]), ok


def _rotate_to_goal(state: RotateToGoalState, twists, poses, steps, cfg) -> tuple[np.ndarray, np.ndarray]:
    n = len(twists)
    if not state.in_window:
        return np.zeros(n), np.ones(n, bool)
    lookahead = cfg.RotateToGoal.lookahead_time
    if lookahead >= 0.0:
        at = np.minimum(steps, np.floor(lookahead / (cfg.sim_time / steps)).astype(np.int64))
        end_yaw = poses[np.arange(n), at, 2]
    else:
        end_yaw = poses[:, -1, 2]
    rotation = np.abs(angle_diff(end_yaw, state.goal_yaw))
    speed_sq = twists[:, 0] ** 2
    if not state.rotating:
        return speed_sq * cfg.RotateToGoal.slowing_factor + rotation, speed_sq < state.current_speed_sq
    return rotation, twists[:, 0] == 0.0


def score_all(cfg, problem: LocalProblem, twists, poses, steps, rotate, oscillation):
    """Totals (N,), which trajectories are legal (N,), and how many each critic refused first
    (Nav2's IllegalTrajectoryTracker). ``poses`` and ``steps`` as ``dwb.generate_trajectories``
    gives them; ``rotate`` and ``oscillation`` the stateful critics' state."""
    n = len(twists)
    total, legal = np.zeros(n), np.ones(n, bool)
    refused: dict[str, int] = {}

    def weight():
        return _real_poses(poses, steps, cfg.include_last_point)

    start = Pose2D(*poses[0, 0]) if n else None
    res = problem.local.resolution
    for name in cfg.critics:
        params = getattr(cfg, name)
        scale = params.scale
        if name == "PathAlign" and n:
            if math.hypot(*(poses[0, 0, :2] - problem.goal)) <= params.forward_point_distance:
                scale = 0.0  # at the goal, alignment to the path means nothing
        if name in MAP_GRID_CRITICS:
            scale *= res * 0.5
        if scale == 0.0:
            continue
        if name == "RotateToGoal":
            raw, ok = _rotate_to_goal(rotate, twists, poses, steps, cfg)
        elif name == "Oscillation":
            raw, ok = np.zeros(n), ~oscillation.oscillating(twists)
        elif name == "BaseObstacle":
            raw, ok = _base_obstacle(problem, poses, weight, params)
        elif name in ("PathDist", "GoalDist"):
            grid = problem.grid("path" if name == "PathDist" else "goal")
            raw, ok = _map_grid(problem, grid, poses, None, weight, params.aggregation_type, True)
        else:
            forward = params.forward_point_distance
            grid = problem.grid("path" if name == "PathAlign" else "goal", forward, start)
            last_only = params.aggregation_type == "last"
            ahead = _forward(poses[:, -1:] if last_only else poses, forward)
            raw, ok = _map_grid(problem, grid, poses, ahead, weight, params.aggregation_type, False)
        newly = legal & ~ok
        if newly.any():
            refused[name] = int(newly.sum())
        legal &= ok
        total = total + raw * scale
    return total, legal, refused

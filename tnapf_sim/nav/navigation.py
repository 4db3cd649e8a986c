"""Driving a planned path in the simulator: localisation on the built map, pure pursuit, the
collision monitor, a bounded recovery, and the figures of the drive."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np

from tnapf_sim.config_tree import require_count, require_positive
from tnapf_sim.control.collision_monitor import CollisionMonitorConfig, must_stop, slow_down
from tnapf_sim.control.goal_checker import GoalChecker, RotateToGoal
from tnapf_sim.control.pure_pursuit import PurePursuitConfig, RegulatedPurePursuit
from tnapf_sim.defaults import INFLATION_RADIUS, PLANNING_RESOLUTION
from tnapf_sim.errors import PlanningError
from tnapf_sim.grid.costmap import (
    LETHAL_OBSTACLE,
    CostGrid,
    cells_to_waypoints,
    mark_obstacles,
    nearest_free_cell,
)
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.localization.map_matcher import MapLocalizer, MatcherConfig
from tnapf_sim.nav.observers import DriveObserver
from tnapf_sim.planning import plan
from tnapf_sim.planning.smoothing import smooth
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.types import Twist2D
from tnapf_sim.world import WorldSpec


@dataclass(frozen=True)
class NavConfig:
    """Everything between the map and the wheels.

    Attributes:
        planning_resolution: planning grid cell (m); the paper's Figure 16 uses 0.1.
        inflation_radius: obstacles grow by this (m): the Kobuki's 0.176 m radius plus a margin.
            It is the cost grid's inscribed radius: cells this near an obstacle cost 253, so a
            binary planner (which blocks 253 and 254) sees exactly the obstacles grown by it.
        cost_inflation_radius: how far costmap_2d-style inflation costs reach (m; costmap_2d's
            default 0.55).
        cost_scaling_factor: the decay of those costs (1/m; costmap_2d's default 10).
        unknown_is_blocked: plan only through cells the map knows to be free.
        smoothing: "none" or "shortcut" (line-of-sight pruning), applied to every planner alike.
        planning_repeats: timed calls per planner after one warm-up; the median is reported.
        max_drive_time: simulated seconds a drive may take before it is given up.
        max_recoveries: how many back-off-and-replan recoveries before giving up.
        backoff_distance / backoff_speed: the recovery's reverse move.
        controller / goal / matcher: regulated pure pursuit, the goal checker, the localiser.
        monitor: the collision monitor's zones; the robot's radius in it is taken from the
            simulated robot (``SimConfig.robot.base_radius``) when a drive starts.
    """

    planning_resolution: float = PLANNING_RESOLUTION
    inflation_radius: float = INFLATION_RADIUS
    cost_inflation_radius: float = 0.55
    cost_scaling_factor: float = 10.0
    unknown_is_blocked: bool = True
    smoothing: str = "none"
    planning_repeats: int = 5
    max_drive_time: float = 120.0
    max_recoveries: int = 3
    backoff_distance: float = 0.15
    backoff_speed: float = 0.1
    controller: PurePursuitConfig = field(default_factory=PurePursuitConfig)
    goal: GoalChecker = field(default_factory=GoalChecker)
    matcher: MatcherConfig = field(default_factory=MatcherConfig)
    monitor: CollisionMonitorConfig = field(default_factory=CollisionMonitorConfig)

    def __post_init__(self) -> None:
        from tnapf_sim.planning.smoothing import SMOOTHING

        if self.smoothing not in SMOOTHING:
            raise ValueError(
                f"navigation.smoothing must be one of {', '.join(SMOOTHING)}, got {self.smoothing!r}"
            )
        require_positive(
            "navigation",
            self,
            "planning_resolution",
            "inflation_radius",
            "cost_inflation_radius",
            "cost_scaling_factor",
            "max_drive_time",
            "backoff_distance",
            "backoff_speed",
        )
        require_count("navigation", self, "planning_repeats")
        require_count("navigation", self, "max_recoveries", minimum=0)


def polyline_distance(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of a polyline."""
    a = path[:-1]
    b = path[1:]
    ab = b - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
    out = np.empty(len(points))
    for k, p in enumerate(points):
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / denom, 0.0, 1.0)
        q = a + t[:, None] * ab
        out[k] = np.min(np.hypot(q[:, 0] - p[0], q[:, 1] - p[1]))
    return out


class DriveStatus(enum.StrEnum):
    """How a drive ended."""

    REACHED = "reached"
    TIMEOUT = "timeout"  # max_drive_time ran out
    BLOCKED = "blocked"  # the collision monitor stopped it more often than max_recoveries allow
    REPLANNING_FAILED = "replanning_failed"  # after a recovery no path was left (goal unreachable)


@dataclass
class DriveOutcome:
    """A drive's figures, judged on ground truth, and its true and estimated tracks.

    ``reason`` is ``status`` as text, empty when the goal was reached (as metrics.json has it).
    ``times``, ``true_poses`` and ``estimate_poses`` are each control step's simulated time and
    ``(x, y, yaw)`` poses; ``trajectory`` is the true track in x, y, with the robot coming to
    rest after the last step.
    """

    reached_goal: bool
    reason: str
    collisions: int
    final_position_error_m: float
    mean_localization_error_m: float
    max_localization_error_m: float
    cross_track_rmse_m: float
    driven_length_cm: float
    time_to_goal_s: float | None
    min_clearance_m: float
    recoveries: int
    replans: int
    scan_corrections: int
    scan_rejections: int
    trajectory: np.ndarray = field(repr=False)
    estimates: np.ndarray = field(repr=False)
    times: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    true_poses: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 3)))
    estimate_poses: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 3)))

    @property
    def status(self) -> DriveStatus:
        return DriveStatus.REACHED if self.reached_goal else DriveStatus(self.reason)

    def to_json(self) -> dict:
        return {
            "reached_goal": self.reached_goal,
            "status": self.status.value,
            "reason": self.reason,
            "collisions": self.collisions,
            "final_position_error_m": self.final_position_error_m,
            "mean_localization_error_m": self.mean_localization_error_m,
            "max_localization_error_m": self.max_localization_error_m,
            "cross_track_rmse_m": self.cross_track_rmse_m,
            "driven_length_cm": self.driven_length_cm,
            "time_to_goal_s": self.time_to_goal_s,
            "min_clearance_m": self.min_clearance_m,
            "recoveries": self.recoveries,
            "replans": self.replans,
            "scan_corrections": self.scan_corrections,
            "scan_rejections": self.scan_rejections,
        }


def drive(
    world: WorldSpec,
    grid: OccupancyGrid,
    costmap: OccupancyGrid,
    waypoints: np.ndarray,
    planner: str,
    planner_options: dict,
    config: NavConfig,
    sim_config: SimConfig,
    seed: int,
    observer: DriveObserver | None = None,
    costs: np.ndarray | None = None,
) -> DriveOutcome:
    """Drive from the world's start along ``waypoints`` to its goal; every loop is bounded.

    ``costs`` (the cost grid's values, if the run has one) let a replan of a cost-aware planner
    see the inflation costs too, with what the robot found added as lethal cells.

    ``observer``, if given, is called after every control step as
    ``observer(sim, true_pose, estimate, last_scan, command)``; it must only look (a video
    recorder does), so a run's figures are the same with or without one.
    """
    localizer = MapLocalizer(grid, config.matcher)
    driver = _Driver(world, costmap, waypoints, planner, planner_options, config, sim_config, costs)
    track = _Track()
    with Simulation(world, sim_config, seed=seed) as sim:
        # the operator gives the initial pose, as one does for AMCL; the first scan refines it
        localizer.reset(world.start, sim.odom_pose())
        record = sim.last_scan
        estimate = localizer.correct(record.scan, record.odom_pose)
        last_scan = record.scan
        velocity = Twist2D()
        for _ in range(round(config.max_drive_time * sim_config.control_hz)):
            command = driver.command(estimate, velocity, last_scan)
            if command is None:
                if driver.status is DriveStatus.REACHED:
                    track.time_to_goal = sim.time
                break
            step = sim.step(command)
            velocity = step.command
            for rec in step.scans:
                localizer.correct(rec.scan, rec.odom_pose)
                last_scan = rec.scan
            estimate = localizer.predict(step.odom_pose)
            track.add(step.time, step.true_pose, estimate)
            if observer is not None:
                observer(sim, step.true_pose, estimate, last_scan, step.command)
        track.true_xy.extend(_come_to_rest(sim, sim_config.control_hz))
        final = sim.true_pose()
        collisions = len(sim.collisions)
        min_clearance = sim.min_clearance
    return track.outcome(driver, localizer, final, world.goal, collisions, min_clearance)


class _Driver:
    """What to command at each control step: back off and replan after a stop, turn to the goal's
    heading once there, else follow the path under the collision monitor. ``command`` returns
    None when the drive ends; ``status`` then says how."""

    def __init__(self, world, costmap, waypoints, planner, planner_options, config, sim_config, costs):
        self.goal = world.goal
        self.costmap = costmap
        self.planner = planner
        self.planner_options = planner_options
        self.config = config
        self.costs = costs
        self.control_hz = sim_config.control_hz
        # the monitor guards the robot being simulated: its radius is that robot's, not a copy
        self.monitor = replace(config.monitor, robot_radius=sim_config.robot.base_radius)
        self.controller = RegulatedPurePursuit(config.controller, dt=1.0 / sim_config.control_hz)
        self.controller.set_path(waypoints)
        self.rotate = RotateToGoal()
        self.planned = np.asarray(waypoints, dtype=float)
        self.blocked = costmap.blocked(config.unknown_is_blocked)
        self.status = DriveStatus.TIMEOUT  # until the drive ends otherwise
        self.recoveries = 0
        self.replans = 0
        self.backoff_steps = 0

    def command(self, estimate, velocity, last_scan) -> Twist2D | None:
        if self.backoff_steps > 0:
            return self._back_off(estimate)
        if self.config.goal.position_reached(estimate, self.goal):
            if self.config.goal.reached(estimate, self.goal):
                self.status = DriveStatus.REACHED
                return None
            return self.rotate.compute_command(estimate, self.goal)
        return self._follow(estimate, velocity, last_scan)

    def _back_off(self, estimate) -> Twist2D | None:
        """Reverse for the back-off distance, then replan from where the robot is."""
        self.backoff_steps -= 1
        if self.backoff_steps == 0:
            new = _replan(
                self.costmap, estimate, self.goal, self.planner, self.planner_options, self.config,
                self.blocked, self.costs,
            )  # fmt: skip
            self.replans += 1
            if new is None:
                self.status = DriveStatus.REPLANNING_FAILED
                return None
            self.controller.set_path(new)
        return Twist2D(-self.config.backoff_speed, 0.0)

    def _follow(self, estimate, velocity, last_scan) -> Twist2D | None:
        """Pure pursuit, slowed and, when something is in the way, stopped by the monitor."""
        command = self.controller.compute_command(estimate, velocity)
        command = slow_down(last_scan, command, self.monitor)
        if not must_stop(last_scan, command, self.monitor):
            return command
        if self.recoveries >= self.config.max_recoveries:
            self.status = DriveStatus.BLOCKED
            return None
        self.recoveries += 1
        # what stopped the robot goes into the planning grid, as a costmap's obstacle layer
        # would add it, so the replan does not lead back into it
        self.blocked = mark_obstacles(
            self.costmap, self.blocked, last_scan, estimate, self.config.inflation_radius
        )
        cfg = self.config
        self.backoff_steps = max(1, round(cfg.backoff_distance / cfg.backoff_speed * self.control_hz))
        return Twist2D()


@dataclass
class _Track:
    """The true and estimated positions of a drive, and the figures measured from them."""

    true_xy: list = field(default_factory=list)
    est_xy: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    times: list = field(default_factory=list)
    true_poses: list = field(default_factory=list)
    estimate_poses: list = field(default_factory=list)
    time_to_goal: float | None = None

    def add(self, t, truth, estimate) -> None:
        self.true_xy.append((truth.x, truth.y))
        self.est_xy.append((estimate.x, estimate.y))
        self.errors.append(truth.distance_to(estimate))
        self.times.append(t)
        self.true_poses.append((truth.x, truth.y, truth.yaw))
        self.estimate_poses.append((estimate.x, estimate.y, estimate.yaw))

    def outcome(self, driver, localizer, final, goal, collisions, min_clearance) -> DriveOutcome:
        traj = np.array(self.true_xy) if self.true_xy else np.zeros((0, 2))
        driven = float(np.sum(np.hypot(*np.diff(traj, axis=0).T))) if len(traj) > 1 else 0.0
        planned = driver.planned
        xtrack = polyline_distance(traj, planned) if len(traj) and len(planned) > 1 else np.zeros(1)
        errors = self.errors
        reached = driver.status is DriveStatus.REACHED
        return DriveOutcome(
            reached_goal=reached,
            reason="" if reached else driver.status.value,
            collisions=collisions,
            final_position_error_m=float(math.hypot(final.x - goal.x, final.y - goal.y)),
            mean_localization_error_m=float(np.mean(errors)) if errors else 0.0,
            max_localization_error_m=float(np.max(errors)) if errors else 0.0,
            cross_track_rmse_m=float(np.sqrt(np.mean(xtrack**2))),
            driven_length_cm=100.0 * driven,
            time_to_goal_s=self.time_to_goal,
            min_clearance_m=float(min_clearance),
            recoveries=driver.recoveries,
            replans=driver.replans,
            scan_corrections=localizer.corrections,
            scan_rejections=localizer.rejections,
            trajectory=traj,
            estimates=np.array(self.est_xy) if self.est_xy else np.zeros((0, 2)),
            times=np.array(self.times),
            true_poses=np.array(self.true_poses).reshape(-1, 3),
            estimate_poses=np.array(self.estimate_poses).reshape(-1, 3),
        )


def _come_to_rest(sim: Simulation, control_hz: int) -> list[tuple[float, float]]:
    """Stop commanding, so that the final pose is a standing one (bounded: 2 s); the true
    positions passed on the way."""
    track = []
    for _ in range(2 * control_hz):
        if abs(sim.robot.executed.v) < 1e-9 and abs(sim.robot.executed.omega) < 1e-9:
            break
        step = sim.step(Twist2D())
        track.append((step.true_pose.x, step.true_pose.y))
    return track


def _replan(costmap, estimate, goal, planner, options, config, blocked, costs=None) -> np.ndarray | None:
    """A new path from the estimated pose; None when there is none."""
    start = nearest_free_cell(blocked, costmap.world_to_cell(estimate.x, estimate.y), 3)
    goal_cell = costmap.world_to_cell(goal.x, goal.y)
    if start is None:
        return None
    grid = OccupancyGrid.from_blocked(blocked, costmap.resolution, costmap.origin)
    if costs is not None:
        grid = CostGrid(np.where(blocked, LETHAL_OBSTACLE, costs).astype(np.uint8), grid)
    try:
        result = plan(grid, start, goal_cell, planner=planner, **options)
    except PlanningError:  # what the robot saw covers the goal cell (or it left the grid)
        return None
    if not result.success:
        return None
    cells = smooth(result.points(), blocked, config.smoothing)
    return cells_to_waypoints(costmap, cells, estimate, goal)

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
from tnapf_sim.control.pure_pursuit import PurePursuitConfig, RegulatedPurePursuit, projected_positions
from tnapf_sim.defaults import INFLATION_RADIUS, PLANNING_RESOLUTION
from tnapf_sim.errors import PlanningError
from tnapf_sim.grid.costmap import (
    LETHAL_OBSTACLE,
    CostGrid,
    cells_to_waypoints,
    nearest_free_cell,
)
from tnapf_sim.grid.obstacle_layer import ObstacleLayer, speckle_filter
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.localization.map_matcher import MapLocalizer, MatcherConfig
from tnapf_sim.nav.observers import DriveObserver
from tnapf_sim.planning import plan
from tnapf_sim.planning.smoothing import smooth
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.sim.faults import FaultsConfig, place_on_path
from tnapf_sim.types import Pose2D, Twist2D, wrap_angle
from tnapf_sim.world import WorldSpec

#: The recoveries, tried in this order (round robin) each time no path is left, after Nav2's
#: navigate_to_pose behaviour tree: clear the costmap, spin, wait, back up.
RECOVERIES = ("clear_costmap", "spin", "wait", "back_up")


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
        max_recoveries: recoveries a drive may use in all (Nav2's number_of_retries, 6).
        recoveries: the recoveries tried in turn when no path is left (see :data:`RECOVERIES`).
        backoff_distance / backoff_speed: the back-up recovery's reverse move (m, m/s); also what
            the robot does when the collision monitor stops it.
        spin_angle / spin_speed: the spin recovery (rad, rad/s; Nav2's spin_dist is pi/2).
        wait_time: the wait recovery (s; Nav2's is 5).
        track_unmapped: keep an obstacle layer of what the scans show beyond the map, and replan
            when it blocks the path (off: the map alone, as before faults existed).
        obstacle_range / raytrace_range: how far scans mark and clear (m; Nav2's 2.5 and 3.0).
        explained_distance: a return this close (m) to a mapped obstacle is the map's.
        speckle_distance: the collision monitor and the obstacle layer keep a return only if a
            neighbouring beam's return is this close (m) to it (laser_filters' speckle filter),
            so that lone false returns neither stop the robot nor block the planner.
        monitor_mark_reach: when the collision monitor stops the robot, returns this near (m)
            are marked whether the map explains them or not.
        collision_margin / collision_horizon: each command is projected this long (s; Nav2's
            max_allowed_time_to_collision_up_to_carrot, 1.0) and must keep this far (m) beyond
            the base's radius from the map's obstacles (see ``_Driver._checked_command``).
        stale_scan_limit: a drive whose newest scan has been older than the monitor's
            source_timeout for this long (s) ends "sensor_stale".
        relocalize_attempts / relocalize_spin_speed: when the localiser is lost, this many scans
            are tried against the whole map while the robot turns on the spot this fast.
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
    max_recoveries: int = 6
    recoveries: tuple[str, ...] = RECOVERIES
    backoff_distance: float = 0.15
    backoff_speed: float = 0.1
    spin_angle: float = math.pi / 2
    spin_speed: float = 0.6
    wait_time: float = 5.0
    track_unmapped: bool = True
    obstacle_range: float = 2.5
    raytrace_range: float = 3.0
    explained_distance: float = 0.15
    speckle_distance: float = 0.1
    monitor_mark_reach: float = 1.5
    collision_margin: float = 0.02
    collision_horizon: float = 1.0
    relocalize_attempts: int = 20
    stale_scan_limit: float = 5.0
    relocalize_spin_speed: float = 0.4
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
        require_count("navigation", self, "planning_repeats", "relocalize_attempts")
        require_count("navigation", self, "max_recoveries", minimum=0)
        require_positive(
            "navigation", self, "spin_angle", "spin_speed", "wait_time", "obstacle_range", "raytrace_range",
            "explained_distance", "speckle_distance", "monitor_mark_reach", "relocalize_spin_speed",
            "collision_margin", "collision_horizon", "stale_scan_limit",
        )  # fmt: skip
        unknown = [r for r in self.recoveries if r not in RECOVERIES]
        if not self.recoveries or unknown:
            raise ValueError(
                f"navigation.recoveries must list some of {', '.join(RECOVERIES)}, "
                f"got {list(self.recoveries)}"
            )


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
    GOAL_UNREACHABLE = "goal_unreachable"  # no path was left, and the recoveries did not find one
    LOST = "lost"  # the localiser lost the robot and could not find it on the map again
    SENSOR_STALE = "sensor_stale"  # the lidar's scans came too late to drive on, for too long


@dataclass
class DriveOutcome:
    """A drive's figures, judged on ground truth, and its true and estimated tracks.

    ``reason`` is ``status`` as text, empty when the goal was reached (as metrics.json has it).
    ``times``, ``true_poses`` and ``estimate_poses`` are each control step's simulated time and
    ``(x, y, yaw)`` poses; ``trajectory`` is the true track in x, y, with the robot coming to
    rest after the last step. ``recovery_counts`` counts each recovery by kind (their sum is
    ``recoveries``); ``end_time_s`` is the simulated time the drive ended at, however it ended;
    ``fault_events`` what the faults did and when.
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
    recovery_counts: dict = field(default_factory=lambda: dict.fromkeys(RECOVERIES, 0))
    relocalizations: int = 0
    end_time_s: float = 0.0
    fault_events: list = field(default_factory=list)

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
            "end_time_s": self.end_time_s,
            "min_clearance_m": self.min_clearance_m,
            "recoveries": self.recoveries,
            "recovery_counts": dict(self.recovery_counts),
            "replans": self.replans,
            "relocalizations": self.relocalizations,
            "scan_corrections": self.scan_corrections,
            "scan_rejections": self.scan_rejections,
            "fault_events": [{"t_s": t, "event": text} for t, text in self.fault_events],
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
    faults: FaultsConfig | None = None,
) -> DriveOutcome:
    """Drive from the world's start along ``waypoints`` to its goal; every loop is bounded.

    ``costs`` (the cost grid's values, if the run has one) let a replan of a cost-aware planner
    see the inflation costs too, with what the robot found added as lethal cells.

    ``faults`` are played in the simulator from the drive's start; boxes and slip patches given
    ``on_path`` are put that far along ``waypoints``.

    ``observer``, if given, is called after every control step as
    ``observer(sim, true_pose, estimate, last_scan, command)``; it must only look (a video
    recorder does), so a run's figures are the same with or without one.
    """
    faults = place_on_path(faults or FaultsConfig(), waypoints)
    localizer = MapLocalizer(grid, config.matcher)
    driver = _Driver(
        world, costmap, waypoints, planner, planner_options, config, sim_config, costs, localizer
    )
    track = _Track()
    with Simulation(world, sim_config, seed=seed, faults=faults) as sim:
        # the operator gives the initial pose, as one does for AMCL; the first scan refines it
        localizer.reset(world.start, sim.odom_pose())
        record = sim.last_scan
        estimate = localizer.correct(record.scan, record.odom_pose)
        driver.observe(record, estimate)
        velocity = Twist2D()
        for _ in range(round(config.max_drive_time * sim_config.control_hz)):
            command = driver.command(estimate, velocity, sim.time)
            if command is None:
                if driver.status is DriveStatus.REACHED:
                    track.time_to_goal = sim.time
                break
            step = sim.step(command)
            velocity = step.command
            for rec in step.scans:
                estimate = localizer.correct(rec.scan, rec.odom_pose)
                driver.observe(rec, estimate)
            estimate = localizer.predict(step.odom_pose)
            track.add(step.time, step.true_pose, estimate)
            if observer is not None:
                # the sensor's scan as it came, not the monitor's speckle-filtered copy
                observer(sim, step.true_pose, estimate, driver.last_record.scan, step.command)
        track.end_time = sim.time
        track.true_xy.extend(_come_to_rest(sim, sim_config.control_hz))
        final = sim.true_pose()
        collisions = len(sim.collisions)
        min_clearance = sim.min_clearance
        track.fault_events = list(sim.event_log)
    return track.outcome(driver, localizer, final, world.goal, collisions, min_clearance)


class _Path:
    """The path being followed, sampled every half planning cell, and how far along it the robot is."""

    def __init__(self, costmap: OccupancyGrid, waypoints: np.ndarray) -> None:
        pts = np.asarray(waypoints, dtype=float).reshape(-1, 2)
        step = costmap.resolution / 2
        samples = [pts[:1]]
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            n = max(1, int(math.ceil(math.hypot(*(b - a)) / step)))
            t = np.arange(1, n + 1)[:, None] / n
            samples.append(a + t * (b - a))
        self.points = np.concatenate(samples)
        rows, cols = np.array([costmap.world_to_cell(x, y) for x, y in self.points]).T
        h, w = costmap.shape
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        self.rows = np.clip(rows, 0, h - 1)
        self.cols = np.clip(cols, 0, w - 1)
        self.inside = inside
        self.progress = 0

    def blocked_ahead(self, blocked: np.ndarray, pose: Pose2D) -> bool:
        """Whether a cell of the path ahead of the robot (from its nearest sample on) is in
        ``blocked``."""
        window = self.points[self.progress : self.progress + 80]
        if len(window):
            d = np.hypot(window[:, 0] - pose.x, window[:, 1] - pose.y)
            self.progress += int(np.argmin(d))
        k = self.progress
        return bool(np.any(blocked[self.rows[k:], self.cols[k:]] & self.inside[k:]))


class _Driver:
    """What to command at each control step.

    Following: pure pursuit under the collision monitor; each scan updates the obstacle layer,
    and when what it adds blocks the path ahead the robot replans from where it is. No path left:
    the recoveries in turn (:data:`RECOVERIES`), each ending in a replan, until one finds a path
    or ``max_recoveries`` are spent (goal unreachable). The collision monitor stopping the robot:
    back up and replan (blocked once they are spent). The localiser lost: stand and turn slowly
    while trying to find the robot on the whole map (lost after ``relocalize_attempts`` scans).
    At the goal: turn to its heading. ``command`` returns None when the drive ends; ``status``
    then says how.
    """

    def __init__(
        self, world, costmap, waypoints, planner, planner_options, config, sim_config, costs, localizer
    ):
        self.goal = world.goal
        self.costmap = costmap
        self.planner = planner
        self.planner_options = planner_options
        self.config = config
        self.costs = costs
        self.localizer = localizer
        self.control_hz = sim_config.control_hz
        self.robot_radius = sim_config.robot.base_radius
        # the monitor guards the robot being simulated: its radius is that robot's, not a copy
        self.monitor = replace(config.monitor, robot_radius=sim_config.robot.base_radius)
        self.controller = RegulatedPurePursuit(config.controller, dt=1.0 / sim_config.control_hz)
        self.rotate = RotateToGoal()
        self.planned = np.asarray(waypoints, dtype=float)
        static = costmap.blocked(config.unknown_is_blocked)
        self.layer = ObstacleLayer(
            costmap, static, config.inflation_radius, localizer.distance_to_map,
            config.obstacle_range, config.raytrace_range, config.explained_distance,
        )  # fmt: skip
        self._set_path(waypoints)
        self.status = DriveStatus.TIMEOUT  # until the drive ends otherwise
        self.recoveries = 0
        self.recovery_counts = dict.fromkeys(RECOVERIES, 0)
        self.replans = 0
        self.mode = "follow"
        self.steps_left = 0
        self.turned = 0.0
        self.last_yaw = 0.0
        self.next_recovery = 0
        self.scans_seen = 0
        self.scan_mark = 0
        self.layer_changed = False
        self.relocalize_left = 0
        self.last_record = None
        self.last_scan = None
        self.stale_since = None

    @property
    def blocked(self) -> np.ndarray:
        return self.layer.blocked

    def _set_path(self, waypoints) -> None:
        self.controller.set_path(waypoints)
        self.path = _Path(self.costmap, waypoints)
        # what was blocked when the path was made: only cells blocked since count against it
        # (global_planner's polyline may clip the corner of a cell its planner saw blocked)
        self.blocked_at_plan = self.layer.blocked.copy()

    def observe(self, record, estimate) -> None:
        """A scan arrived and the localiser has taken it: the obstacle layer takes it too, at the
        estimate, if the scan matched the map there. A rejected scan says the estimate may be
        wrong (a robot carried away is still driving on it until it calls itself lost), and its
        returns would be marked in the wrong places."""
        self.last_record = record
        # the monitor and the costmap see the scan through the speckle filter, as ROS's
        # laser_filters chain feeds them; the localiser has matched the raw scan already
        self.last_scan = speckle_filter(record.scan, self.config.speckle_distance)
        self.scans_seen += 1
        if self.config.track_unmapped and self.localizer.rejected_in_a_row == 0:
            self.layer_changed |= self.layer.update(self.last_scan, estimate)

    def command(self, estimate, velocity, time) -> Twist2D | None:
        if self.localizer.lost and self.mode != "relocalize":
            self.mode = "relocalize"
            self.relocalize_left = self.config.relocalize_attempts
            self.scan_mark = self.scans_seen - 1  # try with the scan at hand first
        if self.mode == "relocalize":
            return self._relocalize()
        if time - self.last_scan.time > self.monitor.source_timeout:
            # the monitor's data is too old to drive on (a lidar whose scans come late): stand,
            # and end the drive once it has been so for stale_scan_limit
            if self.stale_since is None:
                self.stale_since = time
            if time - self.stale_since >= self.config.stale_scan_limit:
                self.status = DriveStatus.SENSOR_STALE
                return None
            return Twist2D()
        self.stale_since = None
        if self.mode != "follow":
            return self._recover(estimate)
        if self.config.goal.position_reached(estimate, self.goal):
            if self.config.goal.reached(estimate, self.goal):
                self.status = DriveStatus.REACHED
                return None
            return self.rotate.compute_command(estimate, self.goal)
        if self.layer_changed:
            self.layer_changed = False
            newly = self.blocked & ~self.blocked_at_plan
            if self.path.blocked_ahead(newly, estimate) and not self._replan(estimate):
                return self._start_recovery(estimate)
        return self._follow(estimate, velocity)

    # -- following ------------------------------------------------------------------------------

    def _follow(self, estimate, velocity) -> Twist2D | None:
        """Pure pursuit, slowed and, when something is in the way, stopped by the monitor."""
        command = self._checked_command(estimate, velocity)
        if command is None:  # even the shortest lookahead drives into the map: back up, replan
            return self._back_up(estimate)
        command = slow_down(self.last_scan, command, self.monitor)
        if self.localizer.rejected_in_a_row and abs(command.v) > self.monitor.slowdown_speed:
            # the last scan did not match the map where the robot thinks it is: in doubt, slow
            # down as near an obstacle, so that a robot carried away does not race on blind
            scale = self.monitor.slowdown_speed / abs(command.v)
            command = Twist2D(command.v * scale, command.omega * scale)
        if not must_stop(self.last_scan, command, self.monitor):
            return command
        # what stopped the robot goes into the obstacle layer whether the map explains it or
        # not (a mapped wall closer than planned), so the replan does not lead back into it
        self.layer.force_marks(self.last_scan, estimate, self.config.monitor_mark_reach)
        return self._back_up(estimate)

    def _back_up(self, estimate) -> Twist2D | None:
        """The robot may not go on (no safe command): back up and replan, or end ``blocked``
        once the recoveries are spent, since a back-up is a recovery like any other."""
        if self.recoveries >= self.config.max_recoveries:
            self.status = DriveStatus.BLOCKED
            return None
        return self._begin("back_up", estimate)

    def _checked_command(self, estimate, velocity) -> Twist2D | None:
        """Pure pursuit's command, checked as Nav2's pure pursuit checks it: the base projected
        along it for ``collision_horizon`` seconds (or to the carrot) must keep
        ``collision_margin`` from the map's obstacles and the obstacle layer's marks (see
        :meth:`_gap`). A command that fails is recomputed with half the lookahead, which follows
        the path more tightly past a corner (twice); None when that fails too."""
        cfg = self.config
        lookahead = None
        turn_rate = self.controller.turn_rate  # each try starts from the same ramp state
        now = None  # the room the base has where it stands, found once for every try
        for _ in range(3):
            self.controller.turn_rate = turn_rate
            command = self.controller.compute_command(estimate, velocity, lookahead)
            if abs(command.v) < 1e-6:
                return command
            horizon = min(cfg.collision_horizon, self.controller.last_carrot_distance / abs(command.v))
            pts = projected_positions(estimate, command, horizon)
            if now is None:
                now = self._gap(np.array([estimate.x]), np.array([estimate.y]))[0]
            # a base already too near may still move, as long as it does not get nearer
            if np.all(self._gap(pts[:, 0], pts[:, 1]) >= min(0.0, now) - 1e-3):
                return command
            lookahead = (lookahead or cfg.controller.lookahead_dist) / 2
        return None

    def _gap(self, xs, ys) -> np.ndarray:
        """How much room (m) each point leaves beyond ``collision_margin`` around the base, to the
        map's obstacles and to what the obstacle layer marked (negative: too near). Distances are
        to cells' centres, so each limit grows by half a cell's diagonal."""
        base = self.robot_radius + self.config.collision_margin
        mapped = self.localizer.distance_to_map(xs, ys) - base - self.localizer.grid.resolution / math.sqrt(2)
        reach = base + self.costmap.resolution / math.sqrt(2)
        marked = self.layer.distance_to_marks(xs, ys, reach) - reach
        return np.minimum(mapped, marked)

    def _replan(self, estimate) -> bool:
        new = _replan(
            self.costmap, estimate, self.goal, self.planner, self.planner_options, self.config,
            self.blocked, self.costs,
        )  # fmt: skip
        self.replans += 1
        if new is None:
            return False
        self._set_path(new)
        return True

    # -- recoveries -----------------------------------------------------------------------------

    def _start_recovery(self, estimate) -> Twist2D | None:
        """No path is left: the next recovery in turn, or the end when they are spent."""
        if self.recoveries >= self.config.max_recoveries:
            self.status = DriveStatus.GOAL_UNREACHABLE
            return None
        kinds = self.config.recoveries
        kind = kinds[self.next_recovery % len(kinds)]
        self.next_recovery += 1
        return self._begin(kind, estimate)

    def _begin(self, kind: str, estimate) -> Twist2D:
        cfg = self.config
        self.recoveries += 1
        self.recovery_counts[kind] += 1
        self.mode = kind
        hz = self.control_hz
        if kind == "clear_costmap":
            self.layer.clear()
            self.scan_mark = self.scans_seen  # done once a fresh scan has marked what is there
            self.steps_left = 5 * hz  # a bound; scans come at 5.5 Hz
        elif kind == "spin":
            self.turned, self.last_yaw = 0.0, estimate.yaw
            self.steps_left = int(math.ceil(2.0 * cfg.spin_angle / cfg.spin_speed * hz)) + hz
        elif kind == "wait":
            self.steps_left = max(1, round(cfg.wait_time * hz))
        else:  # back_up
            self.steps_left = max(1, round(cfg.backoff_distance / cfg.backoff_speed * hz))
        return Twist2D()

    def _recover(self, estimate) -> Twist2D | None:
        cfg = self.config
        self.steps_left -= 1
        kind = self.mode
        if kind == "clear_costmap":
            done = self.scans_seen > self.scan_mark
            command = Twist2D()
        elif kind == "spin":
            self.turned += abs(wrap_angle(estimate.yaw - self.last_yaw))
            self.last_yaw = estimate.yaw
            done = self.turned >= cfg.spin_angle
            command = Twist2D(0.0, cfg.spin_speed)
        elif kind == "wait":
            done = False
            command = Twist2D()
        else:
            command = Twist2D(-cfg.backoff_speed, 0.0)
            # backing up looks behind with the monitor, as Nav2's BackUp checks its footprint
            done = must_stop(self.last_scan, command, self.monitor)
        if not (done or self.steps_left <= 0):
            return command
        self.mode = "follow"
        if self._replan(estimate):
            self.layer_changed = False
            return Twist2D()
        return self._start_recovery(estimate)

    # -- lost -----------------------------------------------------------------------------------

    def _relocalize(self) -> Twist2D | None:
        """Stand, turning slowly for new views, and try each new scan against the whole map."""
        if self.scans_seen > self.scan_mark and self.last_record is not None:
            self.scan_mark = self.scans_seen
            record = self.last_record
            found = self.localizer.relocalize(record.scan, record.odom_pose, self.robot_radius)
            if found is not None:
                self.mode = "follow"
                self.layer.clear()  # marks made before the robot knew it was lost are misplaced
                if self._replan(found):
                    return Twist2D()
                return self._start_recovery(found)
            self.relocalize_left -= 1
            if self.relocalize_left <= 0:
                self.status = DriveStatus.LOST
                return None
        return Twist2D(0.0, self.config.relocalize_spin_speed)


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
    end_time: float = 0.0
    fault_events: list = field(default_factory=list)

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
            recovery_counts=dict(driver.recovery_counts),
            relocalizations=localizer.relocalizations,
            end_time_s=self.end_time,
            fault_events=self.fault_events,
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

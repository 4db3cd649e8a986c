"""What the robot is told at each control step of a drive: the navigator, Nav2's bt_navigator
with its default tree (compute a path, follow it; on failure clear the costmap, spin, wait, back
up, each followed by a new path) written as a small state machine with a typed state.

States (:class:`NavigatorState`):

- FOLLOW: the controller follows the path under the command check and the collision monitor;
  each scan updates the obstacle layer, and when what it adds blocks the path ahead the robot
  replans from where it is. No path left: the next behaviour of the recovery sequence.
- RECOVER: a behaviour runs (bounded); when it ends the robot replans, and on failure the next
  behaviour starts, until ``number_of_retries`` are spent (GOAL_UNREACHABLE). The collision
  monitor or the command check stopping the robot starts a back-up (BLOCKED once spent).
- RELOCALIZE: the localiser is lost: stand and turn slowly while each new scan is tried against
  the whole map (LOST after ``relocalize_attempts`` scans).

At the goal's position the robot turns to its heading. :meth:`Navigator.command` returns None
when the drive ends; :attr:`Navigator.status` (a :class:`~tnapf_sim.nav.outcome.DriveStatus`)
says how.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import replace
from time import perf_counter

import numpy as np

from tnapf_sim.control.collision_monitor import must_stop, slow_down
from tnapf_sim.control.cost_view import CostView, with_inscribed_radius
from tnapf_sim.control.goal_checker import RotateToGoal
from tnapf_sim.control.pure_pursuit import projected_positions
from tnapf_sim.grid.costmap_2d import Costmap2D
from tnapf_sim.grid.obstacle_layer import speckle_filter
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.nav.behaviors import BEHAVIORS, Behavior, make_behavior
from tnapf_sim.nav.config import DEFAULT_SEQUENCE, NavConfig
from tnapf_sim.nav.controllers import (
    COMMAND_ATTEMPTS,
    make_controller,
    make_goal_checker,
    make_progress_checker,
    projection_horizon,
)
from tnapf_sim.nav.outcome import DriveStatus
from tnapf_sim.types import Pose2D, Twist2D

#: Path samples (half a planning cell apart) searched ahead of the last nearest one for the
#: robot's progress along the path: 4 m, more than a control step can cover.
PROGRESS_WINDOW = 80
#: A command that moves this little (m/s) is not projected: it cannot collide.
STANDING_SPEED = 1e-6
#: Nav2's footprint_padding (m), the local costmap's: what a controller reading the costmap sees
#: as inscribed is the robot's footprint padded by it, not the planning costmap's padding.
LOCAL_FOOTPRINT_PADDING = 0.01
#: A base already nearer to an obstacle than it should be may still move as long as the
#: projection does not get nearer than it is by more than this (m).
GAP_TOLERANCE = 1e-3


class NavigatorState(enum.Enum):
    FOLLOW = "follow"
    RECOVER = "recover"
    RELOCALIZE = "relocalize"


class FollowedPath:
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
        self.inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        self.rows = np.clip(rows, 0, h - 1)
        self.cols = np.clip(cols, 0, w - 1)
        self.progress = 0

    def blocked_ahead(self, blocked: np.ndarray, pose: Pose2D) -> bool:
        """Whether a cell of the path ahead of the robot (from its nearest sample on) is in
        ``blocked``."""
        window = self.points[self.progress : self.progress + PROGRESS_WINDOW]
        if len(window):
            d = np.hypot(window[:, 0] - pose.x, window[:, 1] - pose.y)
            self.progress += int(np.argmin(d))
        k = self.progress
        return bool(np.any(blocked[self.rows[k:], self.cols[k:]] & self.inside[k:]))


#: ``replan(estimate)``: new waypoints from the estimate to the goal on the costmap as it is
#: now, or None.
Replanner = Callable[[Pose2D], "np.ndarray | None"]


class Navigator:
    """What to command at each control step (see the module docstring)."""

    def __init__(
        self, goal: Pose2D, costmap: Costmap2D, waypoints: np.ndarray, config: NavConfig,
        localizer, replan: Replanner, control_hz: int, robot_radius: float, seed: int = 0,
    ) -> None:  # fmt: skip
        self.goal = goal
        self.layers = costmap  # the drive's own layered costmap: its obstacle layer is this drive's
        self.costmap = costmap.grid
        self.obstacles = costmap.layer("obstacle_layer")
        self.config = config
        self.localizer = localizer
        self.replanner = replan
        self.control_hz = control_hz
        self.robot_radius = robot_radius
        # the monitor guards the robot being simulated: its radius is that robot's footprint's
        self.monitor = replace(config.monitor, robot_radius=robot_radius)
        self.controller = make_controller(config, 1.0 / control_hz, seed)
        self._shared_costs = None
        self._share_costmap()
        self.goal_checker = make_goal_checker(config)
        self.stateful_goal = bool(getattr(self.goal_checker, "stateful", False))
        self.at_goal_position = False
        self.progress = make_progress_checker(config)
        self.rotate = RotateToGoal()
        self.planned = np.asarray(waypoints, dtype=float)
        self.on_replan: Callable[[np.ndarray], None] | None = None
        self._set_path(waypoints)
        self.status = DriveStatus.TIMEOUT  # until the drive ends otherwise
        self.state = NavigatorState.FOLLOW
        # by canonical name (an alias counts as what it stands for), every built-in kind listed
        # even when unused, so metrics.json keeps one shape
        self.sequence = tuple(BEHAVIORS.canonical(name) for name in config.behaviors.sequence)
        self.recoveries = 0
        self.recovery_counts = dict.fromkeys((*DEFAULT_SEQUENCE, *self.sequence), 0)
        self.replans = 0
        self.behavior: Behavior | None = None
        self.steps_left = 0
        self.next_recovery = 0
        self.scans_seen = 0
        self.scan_mark = 0
        self.layer_changed = False
        self.relocalize_left = 0
        self.last_record = None
        self.last_scan = None
        self.stale_since = None
        # what the comparison measures: the executed velocity told at each step (t, v, omega),
        # and the wall time (s) of the controller's calls in each step that asked it
        self.velocities: list[tuple[float, float, float]] = []
        self.control_seconds: list[float] = []

    @property
    def blocked(self) -> np.ndarray:
        return self.layers.blocked

    def clear_costmap(self) -> None:
        self.layers.clear()

    def _share_costmap(self) -> None:
        """A controller that reads the costmap (has ``set_costmap``) gets a view of the drive's
        costmap whenever its costs are not those it was last given: the local costmap, whose
        inscribed band is the robot's own (padded by LOCAL_FOOTPRINT_PADDING)."""
        share = getattr(self.controller, "set_costmap", None)
        if share is None:
            return
        costs = self.layers.costs
        if costs is self._shared_costs:
            return
        self._shared_costs = costs
        ox, oy, yaw = self.layers.geometry.origin
        if yaw != 0:
            raise ValueError(f"a controller reading the costmap needs an unrotated map, got origin yaw {yaw}")
        view = CostView(costs, self.layers.resolution, ox, oy)
        share(with_inscribed_radius(view, self.robot_radius + LOCAL_FOOTPRINT_PADDING))

    def _set_path(self, waypoints) -> None:
        self.controller.set_path(waypoints)
        self.at_goal_position = False  # Nav2's controller server resets its goal checker with each path
        self.path = FollowedPath(self.costmap, waypoints)
        # what was blocked when the path was made: only cells blocked since count against it
        # (global_planner's polyline may clip the corner of a cell its planner saw blocked)
        self.blocked_at_plan = self.layers.blocked.copy()

    def observe(self, record, estimate) -> None:
        """A scan arrived and the localiser has taken it: the obstacle layer takes it too, at the
        estimate, if the scan matched the map there. A rejected scan says the estimate may be
        wrong (a robot carried away is still driving on it until it calls itself lost), and its
        returns would be marked in the wrong places."""
        self.last_record = record
        # the monitor and the costmap see the scan through the speckle filter, as ROS's
        # laser_filters chain feeds them; the localiser has matched the raw scan already
        speckle = self.config.costmap.speckle_distance
        self.last_scan = speckle_filter(record.scan, speckle) if speckle > 0 else record.scan
        self.scans_seen += 1
        if self.config.track_unmapped and self.localizer.rejected_in_a_row == 0:
            self.layer_changed |= self.layers.update(self.last_scan, estimate)

    def command(self, estimate, velocity, time) -> Twist2D | None:
        """What to command at simulated ``time``, the base moving at ``velocity`` (what it
        executed of the last command); None when the drive ends (:attr:`status` says how)."""
        self.velocities.append((time, velocity.v, velocity.omega))
        return self._decide(estimate, velocity, time)

    def _decide(self, estimate, velocity, time) -> Twist2D | None:
        if self.localizer.lost and self.state is not NavigatorState.RELOCALIZE:
            self.state = NavigatorState.RELOCALIZE
            self.relocalize_left = self.config.relocalize_attempts
            self.scan_mark = self.scans_seen - 1  # try with the scan at hand first
        if self.state is NavigatorState.RELOCALIZE:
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
        if self.state is NavigatorState.RECOVER:
            return self._recover(estimate)
        if self.at_goal_position or self.goal_checker.position_reached(estimate, self.goal):
            # a stateful checker (Nav2's default) holds the position as reached and asks for
            # the heading alone until the path changes; another asks for both every step
            self.at_goal_position = self.stateful_goal
            done = (
                self.goal_checker.heading_reached(estimate, self.goal)
                if self.at_goal_position
                else self.goal_checker.reached(estimate, self.goal)
            )
            if done:
                self.status = DriveStatus.REACHED
                return None
            return self.rotate.compute_command(estimate, self.goal)
        if self.layer_changed:
            self.layer_changed = False
            newly = self.blocked & ~self.blocked_at_plan
            if self.path.blocked_ahead(newly, estimate) and not self._replan(estimate):
                return self._start_recovery(estimate)
        if not self.progress.check(estimate, time):
            # following has failed (Nav2's FollowPath aborts): the recovery sequence, as for no path
            self.progress.reset()
            return self._start_recovery(estimate)
        return self._follow(estimate, velocity)

    # -- following ------------------------------------------------------------------------------

    def _follow(self, estimate, velocity) -> Twist2D | None:
        """The controller's command, slowed and, when something is in the way, stopped by the monitor."""
        self._share_costmap()
        command = self._checked_command(estimate, velocity)
        if command is None:  # no valid command, or even the tightest drives into the map: back up, replan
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
        self.obstacles.force_marks(self.last_scan, estimate, self.config.monitor_mark_reach)
        return self._back_up(estimate)

    def _back_up(self, estimate) -> Twist2D | None:
        """The robot may not go on (no safe command): back up and replan, or end ``blocked``
        once the retries are spent, since a back-up is a recovery like any other."""
        if self.recoveries >= self.config.behaviors.number_of_retries:
            self.status = DriveStatus.BLOCKED
            return None
        return self._begin("back_up", estimate)

    def _checked_command(self, estimate, velocity) -> Twist2D | None:
        """The controller's command, checked as Nav2's pure pursuit checks it: the base projected
        along it for ``collision_horizon`` seconds (or to the carrot) must keep
        ``collision_margin`` from the map's obstacles and the obstacle layer's marks (see
        :meth:`_gap`). A command that fails is asked for again, more tightly followed; None when
        every attempt fails or the controller has no command. The wall time of the controller's
        calls (every attempt, not the check) is added to :attr:`control_seconds`."""
        now = None  # the room the base has where it stands, found once for every attempt
        spent = 0.0
        try:
            for attempt in range(COMMAND_ATTEMPTS):
                started = perf_counter()
                command = self.controller.compute_command(estimate, velocity, attempt)
                spent += perf_counter() - started
                if command is None:  # the controller has none (Nav2's NoValidControl)
                    return None
                if abs(command.v) < STANDING_SPEED:
                    return command
                horizon = projection_horizon(self.controller, command, self.config.collision_horizon)
                pts = projected_positions(estimate, command, horizon)
                if now is None:
                    now = self._gap(np.array([estimate.x]), np.array([estimate.y]))[0]
                # a base already too near may still move, as long as it does not get nearer
                if np.all(self._gap(pts[:, 0], pts[:, 1]) >= min(0.0, now) - GAP_TOLERANCE):
                    return command
            return None
        finally:
            self.control_seconds.append(spent)

    def _gap(self, xs, ys) -> np.ndarray:
        """How much room (m) each point leaves beyond ``collision_margin`` around the base, to the
        map's obstacles and to what the obstacle layer marked (negative: too near). Distances are
        to cells' centres (or, on a map with surface points, to where a cell's beams ended, which
        half a cell's diagonal still bounds), so each limit grows by half a cell's diagonal."""
        base = self.robot_radius + self.config.collision_margin
        mapped = self.localizer.distance_to_map(xs, ys) - base - self.localizer.grid.resolution / math.sqrt(2)
        reach = base + self.costmap.resolution / math.sqrt(2)
        marked = self.obstacles.distance_to_marks(xs, ys, reach) - reach
        return np.minimum(mapped, marked)

    def _replan(self, estimate) -> bool:
        new = self.replanner(estimate)
        self.replans += 1
        if new is None:
            return False
        self._set_path(new)
        if self.on_replan is not None:
            self.on_replan(new)
        return True

    # -- recoveries -----------------------------------------------------------------------------

    def _start_recovery(self, estimate) -> Twist2D | None:
        """No path is left: the next behaviour in turn, or the end when the retries are spent."""
        if self.recoveries >= self.config.behaviors.number_of_retries:
            self.status = DriveStatus.GOAL_UNREACHABLE
            return None
        name = self.sequence[self.next_recovery % len(self.sequence)]
        self.next_recovery += 1
        return self._begin(name, estimate)

    def _begin(self, name: str, estimate) -> Twist2D:
        self.recoveries += 1
        self.recovery_counts[name] = self.recovery_counts.get(name, 0) + 1
        self.state = NavigatorState.RECOVER
        self.behavior = make_behavior(name, self.config.behaviors)
        self.steps_left = max(1, int(self.behavior.start(self, estimate)))
        return Twist2D()

    def _recover(self, estimate) -> Twist2D | None:
        self.steps_left -= 1
        command, done = self.behavior.step(self, estimate)
        if not (done or self.steps_left <= 0):
            return command
        self.state = NavigatorState.FOLLOW
        self.behavior = None
        self.progress.reset()  # following starts again, as a new FollowPath does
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
                self.state = NavigatorState.FOLLOW
                self.progress.reset()
                self.layers.clear()  # marks made before the robot knew it was lost are misplaced
                if self._replan(found):
                    return Twist2D()
                return self._start_recovery(found)
            self.relocalize_left -= 1
            if self.relocalize_left <= 0:
                self.status = DriveStatus.LOST
                return None
        return Twist2D(0.0, self.config.relocalize_spin_speed)

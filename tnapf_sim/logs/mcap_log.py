"""A run as an MCAP file of ROS 2 messages, for Foxglove, RViz (after conversion) and any MCAP
reader; no ROS installation is needed to write or read it.

Topics (message types in ``tnapf_sim.logs.messages.DEFINITIONS``):

- ``/scan`` (sensor_msgs/msg/LaserScan): every lidar revolution.
- ``/odom`` (nav_msgs/msg/Odometry), ``/ground_truth`` (geometry_msgs/msg/PoseStamped) and
  ``/cmd_vel`` (geometry_msgs/msg/Twist, the twist the base executed): every control step.
- ``/tf`` (tf2_msgs/msg/TFMessage): ``odom -> base_link`` every control step (and, in the mapping
  drive, at each scan's stamp); ``map -> odom`` at every gmapping update of the mapping drive and
  every control step of a navigation drive.
- ``/map`` (nav_msgs/msg/OccupancyGrid, ROS values), ``/costmap`` (the cost grid, 0-100 as a
  costmap publishes it) when planning starts; ``/plan/<planner>`` (nav_msgs/msg/Path) before its drive.

Every message is stamped with the simulation clock. Each drive restarts the simulator's clock, so
the log places the drives one after another: the mapping drive from 0, planning 0.5 s after it,
each navigation drive 1 s after the previous stretch ends, opened by a ``/rosout`` line
``"<planner>: drive starts"`` (``tnapf-sim mapping --input`` maps one stretch, the mapping drive
unless told otherwise, and never splices drives). The file is written under a temporary
name and renamed when the run has finished; a run that fails leaves nothing.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.logs import messages as msg
from tnapf_sim.types import Pose2D, Scan, Twist2D

#: topic -> message type, for every fixed topic (plans are ``/plan/<planner>``, Path).
TOPICS = {
    "/scan": "sensor_msgs/msg/LaserScan",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/ground_truth": "geometry_msgs/msg/PoseStamped",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/costmap": "nav_msgs/msg/OccupancyGrid",
    "/rosout": "rcl_interfaces/msg/Log",
}
PLAN_TYPE = "nav_msgs/msg/Path"
#: How the ``/rosout`` line that opens each navigation drive ends (``"<planner>: drive starts"``):
#: a reader cuts the log there (``tnapf_sim.logs.stretches``), since each drive restarts the robot.
DRIVE_STARTS = "drive starts"


class McapRunLog:
    """Follows a run (mapping, planning, drives) and writes it as MCAP; see the module docstring.

    Args:
        path: the ``.mcap`` file to write.
        scan_period: seconds per lidar revolution as simulated (``SimConfig.scan_steps /
            physics_hz``), the LaserScan ``scan_time``.
    """

    def __init__(self, path: str | Path, scan_period: float) -> None:
        from mcap_ros2.writer import Writer

        self.path = Path(path)
        self.scan_period = scan_period
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent)
        self._tmp = Path(tmp)
        self._file = os.fdopen(fd, "wb")
        self._writer = Writer(self._file)
        self._schemas: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self._offset = 0.0  # where the current stretch's clock starts in the log
        self._last = 0.0  # the latest stamp written
        self._last_scan_time: float | None = None
        self._events_logged = 0
        self._planner = ""
        self._open = True

    # -- writing -------------------------------------------------------------------------------

    def _write(self, topic: str, datatype: str, message: dict, t: float) -> None:
        schema = self._schemas.get(datatype)
        if schema is None:
            schema = self._writer.register_msgdef(datatype, msg.DEFINITIONS[datatype])
            self._schemas[datatype] = schema
        ns = int(round(t * 1e9))
        self._writer.write_message(topic, schema, message, log_time=ns, publish_time=ns)
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self._last = max(self._last, t)

    def _control_step(self, t: float, odom: Pose2D, truth: Pose2D, command: Twist2D) -> None:
        self._write("/odom", TOPICS["/odom"], msg.odometry(odom, command, t), t)
        self._write("/ground_truth", TOPICS["/ground_truth"], msg.pose_stamped(truth, t), t)
        self._write("/cmd_vel", TOPICS["/cmd_vel"], msg.twist(command), t)

    def _scan(self, scan: Scan) -> None:
        t = self._offset + scan.time
        self._write("/scan", TOPICS["/scan"], msg.laser_scan(scan, t, self.scan_period), t)

    # -- the mapping drive ---------------------------------------------------------------------

    def on_mapping_step(self, step) -> None:
        """One control step of the mapping drive (a ``sim.SimStep``)."""
        t = self._offset + step.time
        self._control_step(t, step.odom_pose, step.true_pose, step.command)
        tf = {"transforms": [msg.transform("odom", "base_link", step.odom_pose, t)]}
        self._write("/tf", TOPICS["/tf"], tf, t)

    def on_mapping_scan(self, record) -> None:
        """A scan the filter is given (a ``sim.ScanRecord``), with the odometry at its own instant
        on ``/tf``, as a robot's tf buffer would give it: the log can be mapped again
        (``tnapf-sim mapping --input``) from exactly what the filter saw."""
        self._scan(record.scan)
        ts = self._offset + record.scan.time
        tf = {"transforms": [msg.transform("odom", "base_link", record.odom_pose, ts)]}
        self._write("/tf", TOPICS["/tf"], tf, ts)

    def end_mapping(self, mapping) -> None:
        """The filter's corrections (``map -> odom`` at each update) and the built map."""
        for t, est, odo in zip(mapping.times, mapping.estimate, mapping.odometry, strict=True):
            estimate, odom = Pose2D(*est), Pose2D(*odo)
            correction = estimate.compose(Pose2D(0.0, 0.0, 0.0).relative_to(odom))
            tf = {"transforms": [msg.transform("map", "odom", correction, self._offset + t)]}
            self._write("/tf", TOPICS["/tf"], tf, self._offset + t)
        self._write("/map", TOPICS["/map"], msg.occupancy_grid(mapping.grid, self._last), self._last)

    # -- planning and the navigation drives ----------------------------------------------------

    def begin_planning(self, grid: OccupancyGrid, cost_grid) -> None:
        """The map planned on and the cost grid, just after the mapping drive (or at 0)."""
        t = self._last + 0.5 if self.counts else 0.0
        self._write("/map", TOPICS["/map"], msg.occupancy_grid(grid, t), t)
        values = msg.ros_costmap_values(cost_grid.costs)
        self._write("/costmap", TOPICS["/costmap"], msg.occupancy_grid(cost_grid.grid, t, values), t)

    def begin_drive(
        self, planner: str, grid: OccupancyGrid, costmap: OccupancyGrid, waypoints: np.ndarray, details
    ) -> None:
        """A navigation drive starts, 1 s after the previous stretch: its plan, and the ``/rosout``
        line by which a reader knows the robot was put back at the start."""
        self._offset = self._last + 1.0
        self._last_scan_time = None
        self._events_logged = 0
        self._planner = planner
        self._write(f"/plan/{planner}", PLAN_TYPE, msg.path(waypoints, self._offset), self._offset)
        self._write(
            "/rosout",
            TOPICS["/rosout"],
            msg.log_entry(f"{planner}: {DRIVE_STARTS}", self._offset),
            self._offset,
        )

    def on_replan(self, planner: str, waypoints: np.ndarray) -> None:
        """A new path in the middle of a drive, on the drive's plan topic, stamped with the last
        control step (as a planner server publishes each plan it makes)."""
        self._write(f"/plan/{planner}", PLAN_TYPE, msg.path(waypoints, self._last), self._last)

    def on_step(self, sim, true_pose: Pose2D, estimate: Pose2D, scan: Scan, command: Twist2D) -> None:
        """One control step of a navigation drive (a ``nav.observers.RunObserver`` event)."""
        if self._last_scan_time is None or scan.time > self._last_scan_time:
            self._last_scan_time = scan.time
            self._scan(scan)
        t = self._offset + sim.time
        for at, text in sim.event_log[self._events_logged :]:  # what the faults did, as it happened
            te = self._offset + at
            self._write("/rosout", TOPICS["/rosout"], msg.log_entry(f"fault: {text}", te, msg.LOG_WARN), te)
        self._events_logged = len(sim.event_log)
        odom = sim.odom_pose()
        self._control_step(t, odom, true_pose, command)
        self._write("/tf", TOPICS["/tf"], msg.tf_message(estimate, odom, t), t)

    # -- the file ------------------------------------------------------------------------------

    def close(self) -> None:
        """Finish the file and put it in place."""
        if not self._open:
            return
        self._open = False
        self._writer.finish()
        self._file.close()
        os.chmod(self._tmp, 0o644)
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        """Drop the file (a run that failed leaves no log)."""
        if not self._open:
            return
        self._open = False
        try:
            self._file.close()
        finally:
            self._tmp.unlink(missing_ok=True)

"""The ROS 2 messages a run log holds: their definitions (the concatenated form MCAP's ``ros2msg``
schema encoding takes) and builders from the project's own types.

Frames follow REP-105 (``map`` -> ``odom`` -> ``base_link``; the lidar sits at ``base_link``'s
origin, as the simulated one does); angles and ranges follow REP-103 and REP-117; map cells use
the ROS occupancy values (-1 unknown, 0 free, 100 occupied).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tnapf_sim.grid.costmap import INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.types import Pose2D, Scan, Twist2D

_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
_POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
_QUATERNION = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
_POSE = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
_VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
_TWIST = "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n"
_POSE_STAMPED = "MSG: geometry_msgs/PoseStamped\nstd_msgs/Header header\nPose pose\n"


def _definition(main: str, *dependencies: str) -> str:
    """A message definition followed by its dependencies, separated as ROS 2 tools write them."""
    separator = "=" * 80 + "\n"
    return main + "".join(separator + dep for dep in dependencies)


#: message type -> definition text.
DEFINITIONS: dict[str, str] = {
    "sensor_msgs/msg/LaserScan": _definition(
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
        "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n"
        "float32[] ranges\nfloat32[] intensities\n",
        _HEADER,
        _TIME,
    ),
    "nav_msgs/msg/Odometry": _definition(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        _HEADER,
        _TIME,
        "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n",
        _POSE,
        _POINT,
        _QUATERNION,
        "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n",
        _TWIST,
        _VECTOR3,
    ),
    "tf2_msgs/msg/TFMessage": _definition(
        "geometry_msgs/TransformStamped[] transforms\n",
        "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\n"
        "Transform transform\n",
        _HEADER,
        _TIME,
        "MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n",
        _VECTOR3,
        _QUATERNION,
    ),
    "geometry_msgs/msg/PoseStamped": _definition(
        "std_msgs/Header header\nPose pose\n", _HEADER, _TIME, _POSE, _POINT, _QUATERNION
    ),
    "geometry_msgs/msg/Twist": _definition("Vector3 linear\nVector3 angular\n", _VECTOR3),
    "nav_msgs/msg/OccupancyGrid": _definition(
        "std_msgs/Header header\nMapMetaData info\nint8[] data\n",
        _HEADER,
        _TIME,
        "MSG: nav_msgs/MapMetaData\nbuiltin_interfaces/Time map_load_time\nfloat32 resolution\n"
        "uint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
        "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n",
        _POINT,
        _QUATERNION,
    ),
    "rcl_interfaces/msg/Log": _definition(
        "builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n"
        "string function\nuint32 line\n",
        _TIME,
    ),
    "nav_msgs/msg/Path": _definition(
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
        _HEADER,
        _TIME,
        _POSE_STAMPED,
        _POSE,
        _POINT,
        _QUATERNION,
    ),
}


#: rcl_interfaces/Log levels.
LOG_INFO = 20
LOG_WARN = 30


def log_entry(text: str, t: float, level: int = LOG_INFO, name: str = "tnapf_sim") -> dict[str, Any]:
    """A ``/rosout`` line, as Foxglove's Log panel and rqt_console show them."""
    return {
        "stamp": stamp(t),
        "level": level,
        "name": name,
        "msg": text,
        "file": "",
        "function": "",
        "line": 0,
    }


def stamp(t: float) -> dict[str, int]:
    """builtin_interfaces/Time of ``t`` seconds (rounded to the nanosecond)."""
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def header(t: float, frame: str) -> dict[str, Any]:
    return {"stamp": stamp(t), "frame_id": frame}


def quaternion(yaw: float) -> dict[str, float]:
    """The rotation about z by ``yaw`` (REP-103: counter-clockwise)."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def pose(p: Pose2D) -> dict[str, Any]:
    return {"position": {"x": p.x, "y": p.y, "z": 0.0}, "orientation": quaternion(p.yaw)}


def laser_scan(scan: Scan, t: float, period: float, frame: str = "base_link") -> dict[str, Any]:
    """sensor_msgs/LaserScan: the scan's REP-117 ranges as they are (+inf nothing within range,
    -inf closer than range_min, NaN a dropped beam); one revolution per ``period`` seconds."""
    n = len(scan.ranges)
    increment = (scan.angles[-1] - scan.angles[0]) / (n - 1) if n > 1 else 0.0
    return {
        "header": header(t, frame),
        "angle_min": float(scan.angles[0]),
        "angle_max": float(scan.angles[-1]),
        "angle_increment": float(increment),
        "time_increment": period / n if n else 0.0,
        "scan_time": period,
        "range_min": float(scan.range_min),
        "range_max": float(scan.range_max),
        "ranges": np.asarray(scan.ranges, dtype=np.float32).tolist(),
        "intensities": [],
    }


def odometry(odom: Pose2D, velocity: Twist2D, t: float) -> dict[str, Any]:
    """nav_msgs/Odometry of the wheel odometry, twist in ``base_link`` (covariances not modelled: 0)."""
    zero = [0.0] * 36
    return {
        "header": header(t, "odom"),
        "child_frame_id": "base_link",
        "pose": {"pose": pose(odom), "covariance": zero},
        "twist": {"twist": twist(velocity), "covariance": zero},
    }


def twist(v: Twist2D) -> dict[str, Any]:
    return {"linear": {"x": v.v, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": v.omega}}


def transform(parent: str, child: str, p: Pose2D, t: float) -> dict[str, Any]:
    return {
        "header": header(t, parent),
        "child_frame_id": child,
        "transform": {"translation": {"x": p.x, "y": p.y, "z": 0.0}, "rotation": quaternion(p.yaw)},
    }


def tf_message(estimate: Pose2D, odom: Pose2D, t: float) -> dict[str, Any]:
    """tf2_msgs/TFMessage with map -> odom (what localisation corrects: estimate * odom^-1) and
    odom -> base_link (wheel odometry), as a ROS robot publishes them."""
    map_to_odom = estimate.compose(Pose2D(0.0, 0.0, 0.0).relative_to(odom))
    return {"transforms": [transform("map", "odom", map_to_odom, t), transform("odom", "base_link", odom, t)]}


def pose_stamped(p: Pose2D, t: float, frame: str = "map") -> dict[str, Any]:
    return {"header": header(t, frame), "pose": pose(p)}


def ros_map_values(grid: OccupancyGrid) -> np.ndarray:
    """The grid's cells as ROS occupancy values: -1 unknown, 0 free, 100 occupied."""
    values = np.zeros(grid.shape, dtype=np.int8)
    values[grid.occupied] = 100
    values[grid.unknown] = -1
    return values


def ros_costmap_values(costs: np.ndarray) -> np.ndarray:
    """costmap_2d costs as the 0-100 values a costmap publishes on an OccupancyGrid: 0 free,
    100 lethal, 99 inscribed, 1-98 the inflation costs scaled, -1 unknown."""
    c = np.asarray(costs, dtype=np.int32)
    values = np.where(c == 0, 0, 1 + (c - 1) * 97 // 251).astype(np.int8)
    values[c == INSCRIBED_INFLATED_OBSTACLE] = 99
    values[c == LETHAL_OBSTACLE] = 100
    values[c == NO_INFORMATION] = -1
    return values


def occupancy_grid(grid: OccupancyGrid, t: float, values: np.ndarray | None = None) -> dict[str, Any]:
    """nav_msgs/OccupancyGrid, rows from the bottom (row-major from the origin, as ROS has it)."""
    data = ros_map_values(grid) if values is None else values
    x0, y0, yaw0 = grid.origin
    return {
        "header": header(t, "map"),
        "info": {
            "map_load_time": stamp(t),
            "resolution": float(grid.resolution),
            "width": int(grid.width),
            "height": int(grid.height),
            "origin": pose(Pose2D(x0, y0, yaw0)),
        },
        "data": np.ascontiguousarray(data, dtype=np.int8).ravel().tolist(),
    }


def path(points: np.ndarray, t: float) -> dict[str, Any]:
    """nav_msgs/Path through ``points`` (world x, y), each pose heading along its segment."""
    pts = np.asarray(points, dtype=float)
    poses = []
    for k, (x, y) in enumerate(pts):
        nxt = pts[min(k + 1, len(pts) - 1)]
        prv = pts[max(k - 1, 0)]
        dx, dy = (nxt - (x, y)) if k + 1 < len(pts) else ((x, y) - prv)
        yaw = math.atan2(dy, dx) if dx or dy else 0.0
        poses.append(pose_stamped(Pose2D(float(x), float(y), yaw), t))
    return {"header": header(t, "map"), "poses": poses}

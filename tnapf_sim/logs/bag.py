"""ROS 2 recordings (a bare ``.mcap`` file, or a rosbag2 folder with MCAP or sqlite3 storage) read
into a :class:`~tnapf_sim.slam.recorded.Recording`, with no ROS installation: ``.mcap`` files with
the ``mcap`` reader and its ROS 2 decoder, rosbag2 folders with the ``rosbags`` package.

- Scans: ``sensor_msgs/msg/LaserScan`` on ``scan_topic``, any angle range and beam count. A
  reading outside [range_min, range_max] or not finite is "no return" (REP-117).
- Odometry at each scan's stamp, linearly interpolated between the two samples around it (taken as
  is when one falls on the stamp): from the ``odom_frame`` -> base transforms on ``/tf`` (the
  default), or from an ``nav_msgs/msg/Odometry`` topic. Scans outside the odometry's time span are
  skipped and counted.
- The laser's mounting: the base -> laser-frame transform on ``/tf_static`` when there is one
  (else the laser is taken to sit at the base's origin).
- A reference trajectory, when the recording has one: ``geometry_msgs/msg/PoseStamped`` on
  ``/ground_truth``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tnapf_sim.errors import InputFileError
from tnapf_sim.slam.recorded import Recording
from tnapf_sim.types import Pose2D, Scan


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _messages(path: Path, topics: set[str]):
    """(topic, message) in log-time order, from a .mcap file or a rosbag2 folder."""
    if path.is_file() and path.suffix == ".mcap":
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory

        with path.open("rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            for _, channel, _, msg in reader.iter_decoded_messages(
                topics=sorted(topics), log_time_order=True
            ):
                yield channel.topic, msg
        return
    from rosbags.highlevel import AnyReader

    folder = path.parent if path.is_file() else path
    with AnyReader([folder]) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        for connection, _, raw in reader.messages(connections=connections):
            yield connection.topic, reader.deserialize(raw, connection.msgtype)


def _interpolate(times: np.ndarray, poses: np.ndarray, t: float) -> Pose2D | None:
    if len(times) == 0 or t < times[0] or t > times[-1]:
        return None
    i = int(np.searchsorted(times, t))
    if times[i] == t:
        x, y, yaw = poses[i]
        return Pose2D(float(x), float(y), float(yaw))
    a, b = poses[i - 1], poses[i]
    w = (t - times[i - 1]) / (times[i] - times[i - 1])
    dyaw = math.atan2(math.sin(b[2] - a[2]), math.cos(b[2] - a[2]))
    return Pose2D(float(a[0] + w * (b[0] - a[0])), float(a[1] + w * (b[1] - a[1])), float(a[2] + w * dyaw))


def read_bag(
    path: str | Path,
    scan_topic: str = "/scan",
    odom_topic: str | None = None,
    odom_frame: str = "odom",
    max_range: float | None = None,
) -> Recording:
    """A ROS 2 recording as a recording of scans with odometry (see the module docstring).

    Raises:
        InputFileError: the file cannot be read, or it has no scans on ``scan_topic`` or no odometry.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError(f"{path}: file not found")
    topics = {scan_topic, "/tf", "/tf_static", "/ground_truth"} | ({odom_topic} if odom_topic else set())
    scans, odom_t, odom_p, truth_t, truth_p = [], [], [], [], []
    mounts: dict[str, Pose2D] = {}
    base_frame = None
    seen_topics = set()
    try:
        for topic, msg in _messages(path, topics):
            seen_topics.add(topic)
            if topic == scan_topic:
                scans.append(msg)
            elif odom_topic is not None and topic == odom_topic:
                p = msg.pose.pose
                odom_t.append(_stamp(msg.header))
                odom_p.append((p.position.x, p.position.y, _yaw(p.orientation)))
                base_frame = base_frame or msg.child_frame_id
            elif topic == "/tf" and odom_topic is None:
                for tf in msg.transforms:
                    if tf.header.frame_id == odom_frame and (base_frame in (None, tf.child_frame_id)):
                        base_frame = tf.child_frame_id
                        tr = tf.transform
                        odom_t.append(_stamp(tf.header))
                        odom_p.append((tr.translation.x, tr.translation.y, _yaw(tr.rotation)))
            elif topic == "/tf_static":
                for tf in msg.transforms:
                    tr = tf.transform
                    mounts[f"{tf.header.frame_id}>{tf.child_frame_id}"] = Pose2D(
                        tr.translation.x, tr.translation.y, _yaw(tr.rotation)
                    )
            elif topic == "/ground_truth":
                truth_t.append(_stamp(msg.header))
                truth_p.append((msg.pose.position.x, msg.pose.position.y, _yaw(msg.pose.orientation)))
    except InputFileError:
        raise
    except Exception as exc:  # a reader's own errors: not a bag, a broken file, an unknown type
        raise InputFileError(f"{path}: cannot read as a ROS 2 recording: {exc}") from None
    if not scans:
        raise InputFileError(f"{path}: no sensor_msgs/msg/LaserScan on topic {scan_topic!r} (topics read: "
                             f"{', '.join(sorted(seen_topics)) or 'none'})")  # fmt: skip
    if not odom_t:
        what = f"topic {odom_topic!r}" if odom_topic else f"/tf transforms from frame {odom_frame!r}"
        raise InputFileError(f"{path}: no odometry ({what})")
    order = np.argsort(odom_t, kind="stable")
    times = np.asarray(odom_t)[order]
    poses = np.asarray(odom_p)[order]
    keep = np.ones(len(times), bool)
    keep[1:] = np.diff(times) > 0  # one sample per stamp
    times, poses = times[keep], poses[keep]
    out_scans, out_odom = [], []
    skipped: dict[str, int] = {}
    for msg in scans:
        t = _stamp(msg.header)
        odom = _interpolate(times, poses, t)
        if odom is None:
            why = "scans outside the odometry's time span"
            skipped[why] = skipped.get(why, 0) + 1
            continue
        mount = mounts.get(f"{base_frame}>{msg.header.frame_id}")
        if mount is not None:
            odom = odom.compose(mount)
        n = len(msg.ranges)
        angles = msg.angle_min + msg.angle_increment * np.arange(n)
        raw = np.asarray(msg.ranges, dtype=np.float64)
        top = min(msg.range_max, max_range) if max_range else msg.range_max
        ranges = np.where(np.isnan(raw), np.nan, raw)
        ranges = np.where(raw > top, np.inf, ranges)
        ranges = np.where(raw < msg.range_min, -np.inf, ranges)
        out_scans.append(Scan(t, angles, ranges, np.isfinite(ranges), float(msg.range_min), float(top)))
        out_odom.append(odom)
    return Recording(
        str(path),
        out_scans,
        out_odom,
        reference=np.asarray(truth_p) if truth_p else None,
        reference_times=np.asarray(truth_t) if truth_t else None,
        skipped=skipped,
    )

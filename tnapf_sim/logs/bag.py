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
- Restarts (a ``tnapf-sim run`` log's drives, a teleport, an odometry reset, a restarted clock):
  the recording is cut into continuous stretches there (``tnapf_sim.logs.stretches``: the drive
  lines on ``/rosout``, jumps of the odometry or ground truth, the clock going back), and odometry
  is interpolated within a stretch only, never across a restart.

A missing reader package (``rosbags`` for rosbag2 folders, ``mcap-ros2-support`` for ``.mcap``
files) is one line naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tnapf_sim.errors import InputFileError
from tnapf_sim.logs.mcap_log import DRIVE_STARTS
from tnapf_sim.logs.stretches import Stretch, clock_restarts, intervals, pose_restarts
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


LASER_SCAN = "sensor_msgs/LaserScan"


def _topics(path: Path) -> dict[str, str]:
    """Every topic of a recording with its message type (empty when they cannot be listed)."""
    try:
        if path.is_file() and path.suffix == ".mcap":
            from mcap.reader import make_reader

            with path.open("rb") as fh:
                summary = make_reader(fh).get_summary()
                if summary is None:
                    return {}
                names = {k: v.name for k, v in summary.schemas.items()}
                return {c.topic: names.get(c.schema_id, "?") for c in summary.channels.values()}
        from rosbags.highlevel import AnyReader

        with AnyReader([path.parent if path.is_file() else path]) as reader:
            return {c.topic: c.msgtype for c in reader.connections}
    except Exception:  # a listing for an error message: the reading itself said what was wrong
        return {}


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


@dataclass
class _Streams:
    """What a recording holds for mapping, each message with its position in the recording."""

    scans: list = field(default_factory=list)  # (position, LaserScan)
    odom: list = field(default_factory=list)  # (position, stamp, (x, y, yaw))
    truth: list = field(default_factory=list)
    starts: list = field(default_factory=list)  # (position, why): /rosout lines of a drive starting
    mounts: dict[str, Pose2D] = field(default_factory=dict)
    base_frame: str | None = None
    seen_topics: set = field(default_factory=set)


def _pose(position, orientation) -> tuple[float, float, float]:
    return (position.x, position.y, _yaw(orientation))


def _take(streams: _Streams, seq: int, topic: str, msg, scan_topic: str, odom_topic, odom_frame: str) -> None:
    if topic == scan_topic:
        streams.scans.append((seq, msg))
    elif odom_topic is not None and topic == odom_topic:
        streams.odom.append(
            (seq, _stamp(msg.header), _pose(msg.pose.pose.position, msg.pose.pose.orientation))
        )
        streams.base_frame = streams.base_frame or msg.child_frame_id
    elif topic == "/tf" and odom_topic is None:
        for tf in msg.transforms:
            if tf.header.frame_id == odom_frame and (streams.base_frame in (None, tf.child_frame_id)):
                streams.base_frame = tf.child_frame_id
                tr = tf.transform
                streams.odom.append((seq, _stamp(tf.header), _pose(tr.translation, tr.rotation)))
    elif topic == "/tf_static":
        for tf in msg.transforms:
            tr = tf.transform
            streams.mounts[f"{tf.header.frame_id}>{tf.child_frame_id}"] = Pose2D(
                *_pose(tr.translation, tr.rotation)
            )
    elif topic == "/ground_truth":
        streams.truth.append((seq, _stamp(msg.header), _pose(msg.pose.position, msg.pose.orientation)))
    elif topic == "/rosout" and msg.msg.endswith(DRIVE_STARTS):
        streams.starts.append((seq, f"/rosout {msg.msg!r} at {_stamp(msg):.2f} s"))


def _read(path: Path, scan_topic: str, odom_topic: str | None, odom_frame: str) -> _Streams:
    topics = {scan_topic, "/tf", "/tf_static", "/ground_truth", "/rosout"} | (
        {odom_topic} if odom_topic else set()
    )
    streams = _Streams()
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        # rosbags' own words name the folder as the missing file
        raise InputFileError(f"{path}: a folder without metadata.yaml, so no rosbag2 recording")
    try:
        for seq, (topic, msg) in enumerate(_messages(path, topics)):
            streams.seen_topics.add(topic)
            _take(streams, seq, topic, msg, scan_topic, odom_topic, odom_frame)
    except InputFileError:
        raise
    except ImportError as exc:  # an install without the reader's package
        package = "rosbags" if "rosbags" in str(exc) else "mcap-ros2-support"
        raise InputFileError(f"{path}: reading it needs the {package!r} package (pip install {package}): "
                             f"{exc}") from None  # fmt: skip
    except Exception as exc:  # a reader's own errors: not a bag, a broken file, an unknown type
        raise InputFileError(f"{path}: cannot read as a ROS 2 recording: {exc}") from None
    if not streams.scans:
        listed = _topics(path)
        scans = sorted(
            t for t, kind in listed.items() if kind.replace("/msg/", "/") == "sensor_msgs/LaserScan"
        )
        raise InputFileError(
            f"{path}: no sensor_msgs/msg/LaserScan on topic {scan_topic!r} (LaserScan topics in it: "
            f"{', '.join(scans) or 'none'}; --scan-topic names another)"
        )
    if not streams.odom:
        what = f"topic {odom_topic!r}" if odom_topic else f"/tf transforms from frame {odom_frame!r}"
        raise InputFileError(f"{path}: no odometry ({what})")
    return streams


def _by_stamp(samples) -> tuple[np.ndarray, np.ndarray]:
    """Stamps in increasing order, one sample per stamp, and their poses."""
    if not samples:
        return np.zeros(0), np.zeros((0, 3))
    stamps = np.array([t for _, t, _ in samples])
    order = np.argsort(stamps, kind="stable")
    times = stamps[order]
    poses = np.array([p for _, _, p in samples])[order]
    keep = np.ones(len(times), bool)
    keep[1:] = np.diff(times) > 0
    return times[keep], poses[keep]


def _scan(msg, max_range: float | None) -> Scan:
    n = len(msg.ranges)
    angles = msg.angle_min + msg.angle_increment * np.arange(n)
    raw = np.asarray(msg.ranges, dtype=np.float64)
    top = min(msg.range_max, max_range) if max_range else msg.range_max
    ranges = np.where(np.isnan(raw), np.nan, raw)
    ranges = np.where(raw > top, np.inf, ranges)
    ranges = np.where(raw < msg.range_min, -np.inf, ranges)
    return Scan(_stamp(msg.header), angles, ranges, np.isfinite(ranges), float(msg.range_min), float(top))


def _stretch(path: Path, streams: _Streams, lo: int, hi: float, begins: str, max_range) -> Stretch | None:
    """The stretch of recording positions [lo, hi), or None when none of its scans can be placed."""

    def inside(samples: list) -> list:
        return [s for s in samples if lo <= s[0] < hi]

    times, poses = _by_stamp(inside(streams.odom))
    out_scans, out_odom = [], []
    skipped: dict[str, int] = {}
    for _, msg in inside(streams.scans):
        odom = _interpolate(times, poses, _stamp(msg.header))
        if odom is None:
            why = "scans outside the odometry's time span"
            skipped[why] = skipped.get(why, 0) + 1
            continue
        mount = streams.mounts.get(f"{streams.base_frame}>{msg.header.frame_id}")
        out_scans.append(_scan(msg, max_range))
        out_odom.append(odom.compose(mount) if mount is not None else odom)
    if not out_scans:
        return None
    truth_t, truth_p = _by_stamp(inside(streams.truth))
    recording = Recording(
        str(path),
        out_scans,
        out_odom,
        reference=truth_p if len(truth_t) else None,
        reference_times=truth_t if len(truth_t) else None,
        skipped=skipped,
    )
    return Stretch(recording, begins, (out_scans[0].time, out_scans[-1].time))


def read_bag_stretches(
    path: str | Path,
    scan_topic: str = "/scan",
    odom_topic: str | None = None,
    odom_frame: str = "odom",
    max_range: float | None = None,
) -> list[Stretch]:
    """A ROS 2 recording as its continuous stretches (``logs.stretches``), each a recording of
    scans with odometry (see the module docstring), in recorded order.

    Raises:
        InputFileError: the file cannot be read, or it has no scans on ``scan_topic``, no odometry,
            or no scan within the odometry's time span.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError(f"{path}: file not found")
    streams = _read(path, scan_topic, odom_topic, odom_frame)
    cuts = list(streams.starts)
    cuts += clock_restarts([(seq, _stamp(msg.header)) for seq, msg in streams.scans], "scans'")
    cuts += pose_restarts(streams.odom, "odometry")
    cuts += pose_restarts(streams.truth, "ground truth", clock=False)
    stretches = []
    for lo, hi, begins in intervals(cuts, [seq for seq, _ in streams.scans]):
        stretch = _stretch(path, streams, lo, hi, begins, max_range)
        if stretch is not None:
            stretches.append(stretch)
    if not stretches:
        raise InputFileError(f"{path}: no scan within the odometry's time span")
    return stretches


def read_bag(
    path: str | Path,
    scan_topic: str = "/scan",
    odom_topic: str | None = None,
    odom_frame: str = "odom",
    max_range: float | None = None,
    stretch: int = 1,
) -> Recording:
    """One continuous stretch of a ROS 2 recording (the first unless ``stretch`` says which, from 1).

    Raises:
        InputFileError: as :func:`read_bag_stretches`, or there is no such stretch.
    """
    stretches = read_bag_stretches(path, scan_topic, odom_topic, odom_frame, max_range)
    if not 1 <= stretch <= len(stretches):
        raise InputFileError(f"{path}: no stretch {stretch}; it has {len(stretches)}")
    return stretches[stretch - 1].recording

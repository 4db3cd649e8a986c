"""Any recorded log by its name: a CARMEN log or a ROS 2 recording, as the stretches mapping runs on."""

from __future__ import annotations

from pathlib import Path

from tnapf_sim.logs.bag import read_bag_stretches
from tnapf_sim.logs.carmen import NOMINAL_HZ, carmen_recording
from tnapf_sim.logs.stretches import RecordedInput, Stretch


def read_recording(
    path: str | Path,
    scan_topic: str = "/scan",
    odom_topic: str | None = None,
    odom_frame: str = "odom",
    max_range: float | None = None,
) -> RecordedInput:
    """A CARMEN log (one stretch) or a ROS 2 recording (cut into stretches), by its name: a folder,
    ``.mcap`` or ``.db3`` is ROS 2, anything else CARMEN.

    Raises:
        InputFileError: as the reader raises it (see ``logs.bag``, ``logs.carmen``).
    """
    path = Path(path)
    if path.is_dir() or path.suffix in (".mcap", ".db3"):
        stretches = read_bag_stretches(path, scan_topic, odom_topic, odom_frame, max_range)
        return RecordedInput(str(path), stretches)
    recording, retimed = carmen_recording(path, max_range)
    span = (recording.scans[0].time, recording.scans[-1].time)
    stretch = Stretch(recording, "the recording starts", span)
    return RecordedInput(str(path), [stretch], retimed, NOMINAL_HZ if retimed else None)

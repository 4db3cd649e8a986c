"""A recording with restarts (a ``tnapf-sim run --log`` file: the mapping drive, then a drive that
puts the robot back at the start) is mapped one continuous stretch at a time, never spliced."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

from tnapf_sim.cli.mapping import main

# the corridor's map area in a simulated run: the world's bounds grown by 1 m
CORRIDOR_EXTENT = "--extent=-1,-1,6.5,7"


@pytest.fixture(scope="module")
def run_log(corridor_run_dir):
    """The session's corridor run (README's first command, logged): its folder holds ``run.mcap``
    (the mapping drive, then the drives of global_planner, tnapf and astar) and ``run/``."""
    return corridor_run_dir


def copy_mcap(source, target, keep=lambda channel, message: True, shift=0):
    """Copy an MCAP file message by message (the CDR bytes as they are) with the mcap library
    alone, keeping what ``keep`` says; a second copy is appended when ``shift`` (ns) is given,
    its log times moved by ``shift`` and its stamps left as they were (a restarted clock)."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    with open(source, "rb") as fh:
        kept = [(s, c, m) for s, c, m in make_reader(fh).iter_messages(log_time_order=True) if keep(c, m)]
    with open(target, "wb") as out:
        writer = Writer(out)
        writer.start()
        schemas, channels = {}, {}
        for schema, channel, _ in kept:
            if schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id]
                )
        for copy in range(2 if shift else 1):
            for _, channel, message in kept:
                t = message.log_time + copy * shift
                writer.add_message(channels[channel.id], t, message.data, t)
        writer.finish()


def first_drive_start(path) -> int:
    """The log time (ns) of the first /rosout line, read with the mcap decoder."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for _, _, message, decoded in reader.iter_decoded_messages(topics=["/rosout"]):
            assert decoded.msg == "global_planner: drive starts"
            return message.log_time
    raise AssertionError("no /rosout line")


def quality(folder):
    return json.loads((folder / "quality.json").read_text())


def test_a_run_log_maps_its_mapping_drive_alone(run_log, tmp_path, capsys):
    """Mapped by default, the run log gives the run's own map and ATE (the mapping drive's), the
    same as the log cut by hand before the drive's /rosout line, and no worse than odometry."""
    alone = tmp_path / "mapping_drive.mcap"
    cut = first_drive_start(run_log / "run.mcap")
    copy_mcap(run_log / "run.mcap", alone, keep=lambda channel, message: message.log_time < cut)
    assert main(["--input", str(run_log / "run.mcap"), CORRIDOR_EXTENT, "--out", str(tmp_path / "run")]) == 0
    err = capsys.readouterr().err
    assert "holds 4 continuous stretches" in err and "mapping stretch 1 " in err and "--stretch N" in err
    assert "stretch 2 from " in err and "'global_planner: drive starts'" in err
    assert main(["--input", str(alone), CORRIDOR_EXTENT, "--out", str(tmp_path / "alone")]) == 0
    from tnapf_sim.grid.rosmap import load_map

    whole, first = (load_map(tmp_path / f / "map.yaml") for f in ("run", "alone"))
    live = load_map(run_log / "run" / "map.yaml")  # the map the run built from its mapping drive
    assert (whole.cells == first.cells).all() and (whole.cells == live.cells).all()
    q, q_alone = quality(tmp_path / "run"), quality(tmp_path / "alone")
    assert (q["stretches"], q["stretch"], q_alone["stretches"]) == (4, 1, 1)
    assert q["ate_m"] == q_alone["ate_m"] and q["updates"] == q_alone["updates"]
    run_map = json.loads((run_log / "run" / "metrics.json").read_text())["map"]
    assert q["ate_m"] == pytest.approx(run_map["ate_m"], abs=1e-6)
    assert q["ate_m"] < q["odometry_ate_m"]


def test_the_stretch_option_maps_a_later_drive_and_refuses_one_past_the_last(run_log, tmp_path, capsys):
    out = tmp_path / "drive"
    assert main(["--input", str(run_log / "run.mcap"), "--stretch", "2", "--out", str(out)]) == 0
    q = quality(out)
    assert (q["stretches"], q["stretch"]) == (4, 2) and "global_planner: drive starts" in q["stretch_begins"]
    # the drive's own ground truth and none of the mapping drive's
    reference = np.loadtxt(out / "trajectories" / "mapping_reference.tum")
    assert reference[0, 0] >= first_drive_start(run_log / "run.mcap") / 1e9
    capsys.readouterr()
    assert main(["--input", str(run_log / "run.mcap"), "--stretch", "5", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "--stretch 5" in err and "4 continuous stretches" in err
    assert not (tmp_path / "x").exists()


def test_a_restarted_clock_cuts_the_recording(run_log, tmp_path):
    """The mapping drive recorded twice, the second copy's stamps starting again from 0 (no
    /rosout line): two stretches, each mapping exactly as the drive alone."""
    from tnapf_sim.logs.bag import read_bag_stretches
    from tnapf_sim.slam import MapExtent
    from tnapf_sim.slam.recorded import map_recording

    cut = first_drive_start(run_log / "run.mcap")
    once, twice = tmp_path / "once.mcap", tmp_path / "twice.mcap"
    keep = lambda channel, message: message.log_time < cut and channel.topic != "/rosout"  # noqa: E731
    copy_mcap(run_log / "run.mcap", once, keep=keep)
    copy_mcap(run_log / "run.mcap", twice, keep=keep, shift=cut)
    (single,) = read_bag_stretches(once)
    first, second = read_bag_stretches(twice)
    assert "clock goes back" in second.begins and first.span == second.span == single.span

    def mapped(recording):
        seed = np.random.SeedSequence(0).spawn(3)[2]
        return map_recording(recording, None, MapExtent(-1.0, -1.0, 6.5, 7.0), seed)

    expected = mapped(single.recording)
    for stretch in (first, second):
        got = mapped(stretch.recording)
        assert (got.grid.cells == expected.grid.cells).all() and got.report["ate_m"] == expected.report[
            "ate_m"
        ]


def write_bag(path, odometry, scan_stamps):
    """A small MCAP: odometry ``(t, x, y, yaw)`` on /tf, five-beam scans at ``scan_stamps``."""
    from mcap_ros2.writer import Writer

    from tnapf_sim.logs import messages as msg
    from tnapf_sim.types import Pose2D, Scan

    events = [(t, "odom", Pose2D(x, y, a)) for t, x, y, a in odometry] + [
        (t, "scan", None) for t in scan_stamps
    ]
    with open(path, "wb") as fh:
        writer = Writer(fh)
        tf, scan_type = "tf2_msgs/msg/TFMessage", "sensor_msgs/msg/LaserScan"
        schemas = {t: writer.register_msgdef(t, msg.DEFINITIONS[t]) for t in (tf, scan_type)}
        for t, kind, pose in sorted(events, key=lambda e: (e[0], e[1])):
            if kind == "odom":
                body = {"transforms": [msg.transform("odom", "base_link", pose, t)]}
                writer.write_message("/tf", schemas[tf], body, log_time=int(t * 1e9))
            else:
                scan = Scan(t, np.linspace(-1, 1, 5), np.full(5, 2.0), np.ones(5, bool), 0.1, 5.0)
                writer.write_message("/scan", schemas[scan_type], msg.laser_scan(scan, t, 0.1),
                                     log_time=int(t * 1e9))  # fmt: skip
        writer.finish()


def test_an_odometry_jump_cuts_and_no_scan_is_placed_across_it(tmp_path):
    """Odometry at 10 Hz that jumps 3.15 m between 1.0 s and 1.1 s: the scan at 1.05 s lies between
    two stretches and is placed in neither; a turn of 2 rad in 0.1 s cuts likewise; a fast but
    possible move (0.15 m in 0.1 s) does not."""
    from tnapf_sim.logs.bag import read_bag_stretches

    steps = [(0.1 * k, 0.15 * k + (3.0 if k > 10 else 0.0), 0.0, 0.0) for k in range(21)]
    steps += [(2.1 + 0.1 * k, 6.0, 0.0, 2.0 if k else 0.0) for k in range(5)]
    path = tmp_path / "jump.mcap"
    write_bag(path, steps, [0.5, 1.05, 1.5, 2.35])
    first, second, third = read_bag_stretches(path)
    assert [s.recording.scans[0].time for s in (first, second, third)] == [0.5, 1.5, 2.35]
    assert first.recording.skipped == {"scans outside the odometry's time span": 1}
    assert first.recording.odometry[0].x == pytest.approx(0.75)
    assert second.recording.odometry[0].x == pytest.approx(3.0 + 2.25)
    assert "odometry jumps 3.15 m" in second.begins and "odometry turns 2.00 rad" in third.begins
    assert math.isclose(third.recording.odometry[0].yaw, 2.0)


def test_a_missing_rosbags_is_one_clear_line(tmp_path, monkeypatch, capsys):
    folder = tmp_path / "bag"
    folder.mkdir()
    (folder / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")  # a rosbag2 folder
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)  # as if rosbags were not installed
    assert main(["--input", str(folder), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err] and "pip install rosbags" in err and str(folder) in err
    assert not (tmp_path / "out").exists()


def test_rosbags_is_a_dependency():
    import tomllib

    from tests.conftest import ROOT

    dependencies = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    assert any(d.split(">")[0].split("=")[0].strip() == "rosbags" for d in dependencies)

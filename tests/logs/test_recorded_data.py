"""gmapping-lite on recorded data: a simulated mapping drive written as a CARMEN log and as an MCAP
file maps to exactly the live run's map and trajectory; CARMEN's own message forms; bad input."""

from __future__ import annotations

import gzip
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from tnapf_sim.errors import InputFileError
from tnapf_sim.logs.carmen import FLASER_MAX_RANGE, flaser_angles, read_carmen

# the corridor's map area in a simulated run: the world's bounds grown by 1 m
CORRIDOR_EXTENT = "--extent=-1,-1,6.5,7"


def tnapf_sim(*args, expect=0):
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", *map(str, args)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == expect, done.stderr
    return done


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    root = tmp_path_factory.mktemp("recorded")
    tnapf_sim("mapping", "--world", "corridor", "--out", root / "live", "--log", root / "run.mcap",
              "--carmen-log", root / "run.log")  # fmt: skip
    return root


def _map(folder):
    from tnapf_sim.grid.rosmap import load_map

    return load_map(folder / "map.yaml")


@pytest.mark.parametrize("recording", ["run.log", "run.mcap"])
def test_a_recorded_simulated_run_maps_to_the_live_runs_map_and_trajectory(recorded, recording):
    out = recorded / f"from_{recording}"
    done = tnapf_sim("mapping", "--input", recorded / recording, CORRIDOR_EXTENT, "--out", out)
    live, again = _map(recorded / "live"), _map(out)
    assert again.origin == live.origin and again.resolution == live.resolution
    assert (again.cells == live.cells).all()
    slam_live = np.loadtxt(recorded / "live" / "trajectories" / "mapping_slam.tum")
    slam_again = np.loadtxt(out / "trajectories" / "mapping_slam.tum")
    assert (slam_again == slam_live).all()
    # the recording's ground truth gives the live run's ATE: exactly from CARMEN's TRUEPOS at each
    # scan, to a micrometre from /ground_truth (control steps, interpolated to the scan stamps)
    quality = json.loads((out / "quality.json").read_text())
    live_quality = json.loads((recorded / "live" / "quality.json").read_text())["quality"]
    assert quality["ate_m"] == pytest.approx(
        live_quality["ate_m"], abs=1e-12 if recording == "run.log" else 1e-6
    )
    assert quality["updates"] == live_quality["updates"] and quality["resamples"] == live_quality["resamples"]
    assert "ATE" in done.stdout and (out / "mapping.png").exists()


def map_in_process(recording, extent=(-1.0, -1.0, 6.5, 7.0)):
    from tnapf_sim.slam import MapExtent
    from tnapf_sim.slam.recorded import map_recording

    seed = np.random.SeedSequence(0).spawn(3)[2]  # as the command derives it from --seed 0
    return map_recording(recording, None, MapExtent(*extent) if extent else None, seed)


def test_the_found_extent_covers_the_drive(recorded):
    result = map_in_process(read_carmen(recorded / "run.log"), extent=None)
    xmin, ymin, xmax, ymax = result.report["extent"]
    odo = result.odometry
    assert (
        xmin < odo[:, 0].min()
        and odo[:, 0].max() < xmax
        and ymin < odo[:, 1].min()
        and odo[:, 1].max() < ymax
    )


def test_flaser_geometry_and_no_return_readings(tmp_path):
    readings = np.full(180, 5.0)
    readings[10] = FLASER_MAX_RANGE  # at the maximum: no return
    readings[11] = 81.9  # beyond it
    line = "FLASER 180 " + " ".join(f"{r:g}" for r in readings) + " 1.0 2.0 0.5 1.0 2.0 0.5 12.5 host 12.6"
    log = tmp_path / "a.log.gz"
    with gzip.open(log, "wt") as fh:
        fh.write("# a comment\nPARAM robot_frontlaser_offset 0.0\nODOM 1 2 0.5 0 0 0 12.4 host 12.4\n")
        fh.write(line + "\nTRUEPOS 1.01 2.0 0.5 1 2 0.5 12.5 host 12.6\nFOO 1 2 3\n")
    rec = read_carmen(log)
    (scan,) = rec.scans
    assert scan.time == 12.5 and rec.odometry[0].yaw == 0.5
    assert np.allclose(scan.angles, flaser_angles(180)) and scan.angles[0] == -math.pi / 2
    assert scan.angles[1] - scan.angles[0] == pytest.approx(math.pi / 180)
    assert np.isinf(scan.ranges[10]) and np.isinf(scan.ranges[11]) and not scan.valid[10]
    assert scan.valid.sum() == 178
    assert rec.skipped == {"PARAM": 1, "ODOM": 1, "unknown FOO": 1}
    assert rec.reference.tolist() == [[1.01, 2.0, 0.5]]
    assert flaser_angles(181)[-1] == pytest.approx(math.pi / 2)  # odd counts span both ends


def test_a_truncated_laser_line_is_one_line_naming_file_and_line(tmp_path):
    log = tmp_path / "bad.log"
    log.write_text("ODOM 0 0 0 0 0 0 1 h 1\nFLASER 180 1.0 2.0 3.0\n")
    with pytest.raises(InputFileError, match=r"bad.log: line 2: malformed FLASER message"):
        read_carmen(log)
    done = tnapf_sim("mapping", "--input", log, "--out", tmp_path / "out", expect=2)
    assert done.stderr.strip().splitlines() == [done.stderr.strip()]
    assert "line 2" in done.stderr and not (tmp_path / "out").exists()


def test_a_gzipped_log_cut_short_is_one_line_naming_the_file(tmp_path):
    readings = " ".join(["2.0"] * 180)
    whole = gzip.compress(f"FLASER 180 {readings} 0 0 0 0 0 0 0 h 0\n".encode() * 200)
    log = tmp_path / "cut.log.gz"
    log.write_bytes(whole[: len(whole) // 2])  # a download that stopped halfway
    with pytest.raises(InputFileError, match=r"cut.log.gz: the gzip stream is damaged or cut short"):
        read_carmen(log)
    done = tnapf_sim("mapping", "--input", log, "--out", tmp_path / "out", expect=2)
    assert done.stderr.strip().splitlines() == [done.stderr.strip()]
    assert "cut short" in done.stderr and not (tmp_path / "out").exists()


def test_a_bag_without_the_topic_or_odometry_says_which(recorded, tmp_path):
    done = tnapf_sim("mapping", "--input", recorded / "run.mcap", "--scan-topic", "/base_scan",
                     "--out", tmp_path / "a", expect=2)  # fmt: skip
    assert "no sensor_msgs/msg/LaserScan on topic '/base_scan' (LaserScan topics in it: /scan;" in done.stderr
    done = tnapf_sim("mapping", "--input", recorded / "run.mcap", "--odom-frame", "world",
                     "--out", tmp_path / "b", expect=2)  # fmt: skip
    assert "no odometry (/tf transforms from frame 'world')" in done.stderr
    # odometry from the Odometry topic instead of /tf: taken at control steps and interpolated,
    # so close to, not the same as, the filter's own
    out = tmp_path / "odom"
    tnapf_sim(
        "mapping", "--input", recorded / "run.mcap", "--odom-topic", "/odom", CORRIDOR_EXTENT, "--out", out
    )
    assert json.loads((out / "quality.json").read_text())["ate_m"] < 0.1


@pytest.mark.parametrize("storage", ["SQLITE3", "MCAP"])
def test_a_rosbag2_folder_maps_like_the_mcap_file_it_was_made_from(recorded, tmp_path, storage):
    """The MCAP log copied message by message (the CDR bytes as they are) into a rosbag2 folder by
    the rosbags writer, in sqlite3 and in MCAP storage, read back through rosbags."""
    from mcap.reader import make_reader
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    typestore = get_typestore(Stores.ROS2_HUMBLE)
    folder = tmp_path / "bag"
    with (
        Writer(folder, version=8, storage_plugin=getattr(StoragePlugin, storage)) as writer,
        open(recorded / "run.mcap", "rb") as fh,
    ):
        connections = {}
        for schema, channel, message in make_reader(fh).iter_messages(
            topics=["/scan", "/tf", "/ground_truth"]
        ):
            if channel.topic not in connections:
                connections[channel.topic] = writer.add_connection(
                    channel.topic, schema.name, typestore=typestore
                )
            writer.write(connections[channel.topic], message.log_time, message.data)
    from tnapf_sim.logs.bag import read_bag

    assert (map_in_process(read_bag(folder)).grid.cells == _map(recorded / "live").cells).all()


def test_a_bags_laser_mounting_and_odometry_interpolation(tmp_path):
    """A laser 0.2 m ahead of the base, turned 90 degrees (from /tf_static), and scans stamped
    between two odometry samples: each scan's pose is the interpolated odometry composed with the
    mounting."""
    from mcap_ros2.writer import Writer

    from tnapf_sim.logs import messages as msg
    from tnapf_sim.logs.bag import read_bag
    from tnapf_sim.types import Pose2D, Scan

    path = tmp_path / "mount.mcap"
    with open(path, "wb") as fh:
        writer = Writer(fh)
        schemas = {t: writer.register_msgdef(t, msg.DEFINITIONS[t]) for t in msg.DEFINITIONS}
        tf, scan_type = "tf2_msgs/msg/TFMessage", "sensor_msgs/msg/LaserScan"
        mount = {"transforms": [msg.transform("base_link", "laser", Pose2D(0.2, 0.0, math.pi / 2), 0.0)]}
        writer.write_message("/tf_static", schemas[tf], mount, log_time=0)
        for k, (t, pose) in enumerate([(1.0, Pose2D(0, 0, 0)), (2.0, Pose2D(1.0, 0, 0.5))]):
            odom = {"transforms": [msg.transform("odom", "base_link", pose, t)]}
            writer.write_message("/tf", schemas[tf], odom, log_time=int(t * 1e9), sequence=k)
        angles = np.linspace(-1.0, 1.0, 5)
        for t in (1.5, 2.5):  # the second lies past the odometry: skipped
            scan = Scan(t, angles, np.array([1.0, np.inf, np.nan, -np.inf, 2.0]),
                        np.array([1, 0, 0, 0, 1], bool), 0.1, 5.0)  # fmt: skip
            body = msg.laser_scan(scan, t, 0.2, frame="laser")
            writer.write_message("/scan", schemas[scan_type], body, log_time=int(t * 1e9))
        writer.finish()
    rec = read_bag(path)
    assert rec.skipped == {"scans outside the odometry's time span": 1}
    (scan,) = rec.scans
    expected = Pose2D(0.5, 0.0, 0.25).compose(Pose2D(0.2, 0.0, math.pi / 2))
    got = rec.odometry[0]
    assert (got.x, got.y, got.yaw) == pytest.approx((expected.x, expected.y, expected.yaw))
    assert np.allclose(scan.angles, angles, atol=1e-6) and scan.valid.tolist() == [
        True,
        False,
        False,
        False,
        True,
    ]
    assert np.isposinf(scan.ranges[1]) and np.isnan(scan.ranges[2]) and np.isneginf(scan.ranges[3])


def test_a_folder_that_is_no_rosbag2_recording_says_so(tmp_path):
    from tnapf_sim.logs.recordings import read_recording

    (tmp_path / "notes.txt").write_text("not a recording")
    with pytest.raises(InputFileError, match=r": a folder without metadata.yaml, so no rosbag2 recording$"):
        read_recording(tmp_path, "/scan", None, "odom", None)

"""Run logs read back by outside tools: the MCAP file by the mcap reader with its ROS 2 decoder, the
TUM trajectories by evo, whose APE must equal the ATE our own code reports.

The commands run through ``tnapf_sim.cli.main`` in this process; the run log is that of the
corridor run the suite shares (``corridor_run_dir`` in tests/conftest.py: mapped, then every
planner driven, recorded and logged)."""

from __future__ import annotations

import json
import math
from collections import Counter

import numpy as np
import pytest
import yaml
from PIL import Image

from tests.conftest import tnapf_sim as run_command
from tnapf_sim.logs.mcap_log import DRIVE_STARTS, PLAN_TYPE, TOPICS


def tnapf_sim(*args, check=True):
    done = run_command(*args)
    assert done.returncode == 0 or not check, done.stderr
    return done


def read_mcap(path):
    """(topic -> message type, topic -> decoded messages) with the mcap reader and ROS 2 decoder."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    types, messages = {}, {}
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            types[channel.topic] = schema.name
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
    return types, messages


@pytest.fixture(scope="module")
def mapped(tmp_path_factory):
    out = tmp_path_factory.mktemp("mapping")
    tnapf_sim("mapping", "--world", "corridor", "--out", out, "--log", out / "mapping.mcap")
    return out


@pytest.fixture(scope="module")
def driven(corridor_run_dir):
    """(the run's folder, its MCAP log, its metrics.json)."""
    folder = corridor_run_dir / "run"
    return folder, corridor_run_dir / "run.mcap", json.loads((folder / "metrics.json").read_text())


def ros_values_of_pgm(folder) -> np.ndarray:
    """map.pgm read as map_server reads a trinary map (independently of our reader), rows from the bottom."""
    meta = yaml.safe_load((folder / "map.yaml").read_text())
    pixels = np.asarray(Image.open(folder / meta["image"]), dtype=float)
    occ = (255.0 - pixels) / 255.0 if not meta["negate"] else pixels / 255.0
    values = np.full(pixels.shape, -1, dtype=np.int8)
    values[occ > meta["occupied_thresh"]] = 100
    values[occ < meta["free_thresh"]] = 0
    return values[::-1]


def test_the_mapping_log_has_every_topic_in_its_type_and_count(mapped):
    types, messages = read_mcap(mapped / "mapping.mcap")
    expected = {t: TOPICS[t] for t in ("/scan", "/odom", "/tf", "/ground_truth", "/cmd_vel", "/map")}
    assert types == expected
    quality = json.loads((mapped / "quality.json").read_text())
    steps = round(quality["sim_time_s"] * 20)  # the control rate
    counts = Counter({topic: len(m) for topic, m in messages.items()})
    assert counts["/odom"] == counts["/cmd_vel"] == counts["/ground_truth"]
    assert abs(counts["/odom"] - steps) <= 4  # sim_time_s is rounded to 0.1 s
    from tnapf_sim.sim import SimConfig

    sim = SimConfig()
    revolution = sim.scan_steps / sim.physics_hz  # 5.5 Hz on whole physics steps: 44 at 240 Hz
    assert abs(counts["/scan"] - quality["sim_time_s"] / revolution) <= 2
    updates = len((mapped / "trajectories" / "mapping_slam.tum").read_text().splitlines()) - 1
    # odom -> base_link each step and at each scan, map -> odom each update
    assert counts["/tf"] == counts["/odom"] + counts["/scan"] + updates
    assert counts["/map"] == 1
    # stamps are the simulation clock and the log is in time order
    stamps = [t for m in messages.values() for t, _ in m]
    assert min(stamps) >= 0 and max(stamps) <= (quality["sim_time_s"] + 1) * 1e9


def test_the_map_message_is_the_map_pgm_beside_it(mapped):
    _, messages = read_mcap(mapped / "mapping.mcap")
    ((_, grid),) = messages["/map"]
    meta = yaml.safe_load((mapped / "map.yaml").read_text())
    assert grid.info.resolution == pytest.approx(meta["resolution"])
    assert [grid.info.origin.position.x, grid.info.origin.position.y] == pytest.approx(meta["origin"][:2])
    data = np.asarray(grid.data, dtype=np.int8).reshape(grid.info.height, grid.info.width)
    assert set(np.unique(data)) <= {-1, 0, 100}
    assert (data == ros_values_of_pgm(mapped)).all()
    assert grid.header.frame_id == "map"


def test_scans_keep_the_a1s_geometry_and_rep_117_values(mapped):
    _, messages = read_mcap(mapped / "mapping.mcap")
    scan = messages["/scan"][10][1]
    assert len(scan.ranges) == 360
    assert scan.angle_min == pytest.approx(-math.pi, abs=1e-6)
    assert scan.angle_increment == pytest.approx(2 * math.pi / 360, rel=1e-5)
    assert scan.angle_min + 359 * scan.angle_increment == pytest.approx(scan.angle_max, abs=1e-5)
    assert scan.range_min == pytest.approx(0.15) and scan.range_max == pytest.approx(12.0)
    assert scan.scan_time == pytest.approx(44 / 240)  # 5.5 Hz rounded to whole physics steps
    every = np.concatenate([np.asarray(m.ranges) for _, m in messages["/scan"]])
    finite = every[np.isfinite(every)]
    assert (finite >= 0.15).all() and (finite <= 12.0).all()
    assert np.isnan(every).any()  # dropped beams stay NaN, not a number a consumer could trust
    assert scan.header.frame_id == "base_link"


def test_the_run_log_has_the_maps_plans_and_a_valid_tf_tree(driven):
    folder, log, metrics = driven
    planners = list(metrics["planners"])
    assert planners == ["global_planner", "tnapf", "astar"]
    types, messages = read_mcap(log)
    assert types == {**TOPICS, **{f"/plan/{p}": PLAN_TYPE for p in planners}}
    assert all(metrics["planners"][p]["drive"]["replans"] == 0 for p in planners)
    assert all(len(messages[f"/plan/{p}"]) == 1 for p in planners)
    # the built map when the mapping drive ends, and the map planned on with its cost grid
    assert len(messages["/map"]) == 2 and len(messages["/costmap"]) == 1
    costmap = np.asarray(messages["/costmap"][0][1].data)
    assert set(np.unique(costmap)) <= set(range(-1, 101)) and (costmap == 100).any() and (costmap == 0).any()
    # the drives: from the /rosout line that opens the first (the mapping drive comes before it)
    opened = [t for t, m in messages["/rosout"] if m.msg.endswith(DRIVE_STARTS)]
    assert len(opened) == len(planners)
    driving = {topic: [(t, m) for t, m in found if t >= opened[0]] for topic, found in messages.items()}
    assert all(t < opened[0] for t, _ in messages["/map"] + messages["/costmap"])
    # one control step per line of the drives' TUM files
    steps = sum(
        len((folder / "trajectories" / f"{p}_truth.tum").read_text().splitlines()) - 1 for p in planners
    )
    assert len(driving["/odom"]) == len(driving["/cmd_vel"]) == len(driving["/ground_truth"]) == steps
    assert len(driving["/tf"]) == steps
    frames = {(tf.header.frame_id, tf.child_frame_id) for _, m in driving["/tf"] for tf in m.transforms}
    assert frames == {("map", "odom"), ("odom", "base_link")}
    # each plan ends at the world's goal
    from tnapf_sim.world import load_world, resolve_world

    goal = load_world(resolve_world("corridor")).goal
    for p in planners:
        last = messages[f"/plan/{p}"][0][1].poses[-1].pose.position
        assert (last.x, last.y) == pytest.approx((goal.x, goal.y), abs=1e-9)


def _ape(estimate, reference):
    from evo.core import metrics, sync
    from evo.tools import file_interface

    est = file_interface.read_tum_trajectory_file(str(estimate))
    ref = file_interface.read_tum_trajectory_file(str(reference))
    ref, est = sync.associate_trajectories(ref, est, max_diff=1e-6)
    assert len(ref.timestamps) == len(est.timestamps) > 10
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    return ape.get_all_statistics()


def test_evos_ape_equals_the_reported_mapping_ate(mapped):
    quality = json.loads((mapped / "quality.json").read_text())["quality"]
    folder = mapped / "trajectories"
    assert _ape(folder / "mapping_slam.tum", folder / "mapping_truth.tum")["rmse"] == pytest.approx(
        quality["ate_m"], abs=1e-3
    )
    assert _ape(folder / "mapping_odometry.tum", folder / "mapping_truth.tum")["rmse"] == pytest.approx(
        quality["odometry_ate_m"], abs=1e-3
    )


def test_evos_ape_equals_each_drives_localisation_error(driven):
    folder, _, metrics = driven
    assert len(metrics["planners"]) == 3
    for p in metrics["planners"]:
        drive = metrics["planners"][p]["drive"]
        stats = _ape(
            folder / "trajectories" / f"{p}_estimate.tum", folder / "trajectories" / f"{p}_truth.tum"
        )
        assert stats["mean"] == pytest.approx(drive["mean_localization_error_m"], abs=1e-3)
        assert stats["max"] == pytest.approx(drive["max_localization_error_m"], abs=1e-3)


def test_a_log_that_is_aborted_leaves_nothing(tmp_path):
    from tnapf_sim.logs.mcap_log import McapRunLog

    log = McapRunLog(tmp_path / "x.mcap", 5.5)
    log.abort()
    assert list(tmp_path.iterdir()) == []


def test_the_shipped_foxglove_layout_shows_only_topics_a_run_log_has():
    from tests.conftest import ROOT

    layout = json.loads((ROOT / "docs" / "foxglove" / "tnapf_sim_layout.json").read_text())
    panels = layout["configById"]
    assert {layout["layout"]["first"], layout["layout"]["second"]} == set(panels)
    (three_d,) = [cfg for name, cfg in panels.items() if name.startswith("3D!")]
    topics = set(TOPICS) | {f"/plan/{p}" for p in ("global_planner", "tnapf", "astar")}
    assert set(three_d["topics"]) <= topics and {"/map", "/scan", "/plan/tnapf"} <= set(three_d["topics"])
    (plot,) = [cfg for name, cfg in panels.items() if name.startswith("Plot!")]
    assert all(p["value"].split(".")[0] in topics for p in plot["paths"])


def test_what_the_faults_did_is_on_rosout_at_its_time(tmp_path, mapped):
    faults = tmp_path / "faults.yaml"
    faults.write_text(
        "faults:\n  events:\n    - {at_s: 1.5, close: door_west}\n    - {at_s: 1.5, close: door_south}\n"
    )
    out = tmp_path / "run"
    tnapf_sim(
        "run", "--map", mapped / "map.yaml", "--planners", "astar", "--faults", faults, "--out", out,
        "--log", out / "run.mcap", check=False,
    )  # fmt: skip
    _, messages = read_mcap(out / "run.mcap")
    lines = [(t, m.msg, m.level) for t, m in messages["/rosout"]]
    assert [text for _, text, _ in lines] == [
        "astar: drive starts", "fault: door door_west closes", "fault: door door_south closes"
    ]  # fmt: skip
    start = lines[0][0]
    assert all(level == 30 for _, _, level in lines[1:])
    assert all(abs((t - start) / 1e9 - 1.5) < 1e-6 for t, _, _ in lines[1:])

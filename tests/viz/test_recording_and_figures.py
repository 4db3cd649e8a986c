"""Videos and report figures: read back, not blank, and recording changes nothing it records."""

import json
import math
import subprocess
import sys

import imageio.v2 as iio2
import imageio.v3 as iio
import numpy as np
import pytest

from tests.nav.golden import GOLDEN, compare
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.nav.pipeline import run_navigation
from tnapf_sim.viz.frames import FrameSize
from tnapf_sim.viz.recorder import RunRecorder
from tnapf_sim.world import load_world, resolve_world


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "corridor.mp4"
    recorder = RunRecorder(out, fps=10, size=FrameSize(320, 160))
    run = run_navigation(load_world(resolve_world("corridor")), seed=0, recorder=recorder)
    recorder.close()
    return out, run


def test_video_reads_back_with_the_right_frames(recorded):
    path, run = recorded
    frames = [f for f in iio2.get_reader(path)]
    expected = sum(math.ceil(len(d.estimates) / 2) for d in run.drives.values())  # 20 Hz control, 10 fps
    assert len(frames) == expected > 100
    assert frames[0].shape == (160, 320, 3)
    diffs = [
        np.abs(frames[i].astype(int) - frames[i + 10].astype(int)).mean()
        for i in range(0, len(frames) - 10, 10)
    ]
    assert min(diffs) > 0.1  # the robot moves: frames change over time
    assert np.std(frames[len(frames) // 2]) > 10  # not blank


def test_recording_does_not_change_the_metrics(recorded):
    _, run = recorded
    compare(without_wall_clock(json.loads(json.dumps(run.metrics.to_json()))), json.loads(GOLDEN.read_text()))


def test_gif_and_bad_outputs(tmp_path):
    from tnapf_sim.viz.video import VideoWriter

    writer = VideoWriter(tmp_path / "a.gif", fps=5)
    for k in range(4):
        writer.append(np.full((32, 48, 3), 60 * k, np.uint8))
    writer.close()
    assert iio.imread(tmp_path / "a.gif").shape == (4, 32, 48, 3)
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]  # no temporary file left
    with pytest.raises(TnapfError, match=r"cannot record to \.avi; use \.mp4 or \.gif"):
        VideoWriter(tmp_path / "a.avi", fps=5)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(TnapfError, match="cannot write"):
        VideoWriter(blocker / "v.mp4", fps=5)
    with pytest.raises(ValueError, match="multiple of 16"):
        FrameSize(300, 160)
    with pytest.raises(ValueError, match="divisor"):
        RunRecorder(tmp_path / "b.mp4", fps=3)


def test_cli_refuses_a_bad_video_path_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.run", "--out", str(out), "--record", str(tmp_path / "v.avi")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and ".mp4 or .gif" in done.stderr  # the message names the suffixes
    assert len(done.stderr.strip().splitlines()) == 1
    assert not out.exists() and not any(tmp_path.glob("*.avi"))


def _not_blank(png: bytes) -> bool:
    img = iio.imread(png)
    return img.ndim == 3 and img.shape[0] > 100 and float(np.std(img)) > 5


def test_table1_and_run_figures_and_the_report(tmp_path, recorded):
    t1 = tmp_path / "t1"
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.table1", "--maps", "20", "--out", str(t1)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in t1.glob("*.png"))
    assert names == [
        "figure10_ratio0.15.png",
        "figure10_ratio0.25.png",
        "figure10_ratio0.35.png",
        "figure11_effects.png",
    ]
    assert all(_not_blank((t1 / n).read_bytes()) for n in names)
    from tnapf_sim.viz.figures import map_with_paths, mapping_result

    _, run = recorded
    m = run.mapping
    assert _not_blank(mapping_result(m.grid, m.truth, m.estimate, m.odometry, m.truth_poses))
    png = map_with_paths(run.grid, run.costmap, run.paths, {}, (1.0, 1.05), (4.6, 4.95))
    assert _not_blank(png)
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "metrics.json").write_text(json.dumps(run.metrics.to_json()))
    (run_dir / "paths.png").write_bytes(png)
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "report", str(run_dir), "--table1", str(t1)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    report = (run_dir / "report.md").read_text()
    assert "## Table 3" in report and "](paths.png)" in report and "figure11_effects" in report
    assert "options changed" not in report
    summary = json.loads((t1 / "table1.json").read_text())
    summary["config"]["tnapf_options"] = {"heuristic": "octile"}
    (t1 / "table1.json").write_text(json.dumps(summary))
    cmd = [sys.executable, "-m", "tnapf_sim.report", str(run_dir), "--table1", str(t1)]
    refused = subprocess.run(cmd, capture_output=True, text=True)
    assert refused.returncode == 2 and "--overwrite" in refused.stderr  # an earlier report is kept
    assert subprocess.run([*cmd, "--overwrite"], capture_output=True, text=True).returncode == 0
    assert "TNAPF options changed from the paper's: heuristic=octile." in (run_dir / "report.md").read_text()

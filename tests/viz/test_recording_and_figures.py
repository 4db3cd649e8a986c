"""Videos and report figures: read back, not blank, and recording changes nothing it records.

The video, figures and metrics are those of the corridor run the suite shares (``tnapf-sim run
--world corridor --record ... --log ...``, run once; see ``corridor_run_dir`` in tests/conftest.py)."""

import json
import math
import shutil
import subprocess
import sys

import imageio.v2 as iio2
import imageio.v3 as iio
import numpy as np
import pytest

from tests.conftest import call
from tests.nav.golden import GOLDEN, compare
from tnapf_sim.cli import main as tnapf_sim
from tnapf_sim.errors import TnapfError
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.viz.frames import FrameSize
from tnapf_sim.viz.recorder import RunRecorder


@pytest.fixture(scope="module")
def recorded(corridor_run_dir):
    """(the video, the run's folder, its metrics.json without the configuration)."""
    metrics = json.loads((corridor_run_dir / "run" / "metrics.json").read_text())
    metrics.pop("config")
    return corridor_run_dir / "run.mp4", corridor_run_dir / "run", metrics


def _steps(tum) -> int:
    """The poses of a TUM file: one a control step for a drive's."""
    return len(tum.read_text().splitlines()) - 1  # a header line first


def test_video_reads_back_with_the_right_frames(recorded):
    path, run_dir, metrics = recorded
    frames = [f for f in iio2.get_reader(path)]
    estimates = [_steps(run_dir / "trajectories" / f"{p}_estimate.tum") for p in metrics["planners"]]
    assert len(estimates) == 3
    expected = sum(math.ceil(n / 2) for n in estimates)  # 20 Hz control, 10 fps
    assert len(frames) == expected > 100
    assert frames[0].shape == (160, 320, 3)
    diffs = [
        np.abs(frames[i].astype(int) - frames[i + 10].astype(int)).mean()
        for i in range(0, len(frames) - 10, 10)
    ]
    assert min(diffs) > 0.1  # the robot moves: frames change over time
    assert np.std(frames[len(frames) // 2]) > 10  # not blank


def test_recording_does_not_change_the_metrics(recorded):
    # the golden file was made without a recorder (or a log): the recorded run gives its figures
    _, _, metrics = recorded
    compare(without_wall_clock(metrics), json.loads(GOLDEN.read_text()))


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


def test_cli_refuses_a_bad_video_path_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    done = call(tnapf_sim, ["run", "--out", out, "--record", tmp_path / "v.avi"], capsys)
    assert done.returncode == 2 and ".mp4 or .gif" in done.stderr  # the message names the suffixes
    assert len(done.stderr.strip().splitlines()) == 1
    assert not out.exists() and not any(tmp_path.glob("*.avi"))


def _not_blank(png: bytes) -> bool:
    img = iio.imread(png)
    return img.ndim == 3 and img.shape[0] > 100 and float(np.std(img)) > 5


def test_table1_and_run_figures_and_the_report(tmp_path, recorded, capsys):
    t1 = tmp_path / "t1"
    # 3 maps in this process: the figures' files and looks do not need 20, nor a cluster
    done = call(tnapf_sim, ["table1", "--maps", "3", "--workers", "1", "--out", t1], capsys)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in t1.glob("*.png"))
    assert names == [
        "figure10_ratio0.15.png",
        "figure10_ratio0.25.png",
        "figure10_ratio0.35.png",
        "figure11_effects.png",
    ]
    assert all(_not_blank((t1 / n).read_bytes()) for n in names)
    _, recorded_dir, _ = recorded
    # the run's own figures (viz.figures' mapping_result and map_with_paths, as the run drew them)
    assert _not_blank((recorded_dir / "mapping.png").read_bytes())
    assert _not_blank((recorded_dir / "paths.png").read_bytes())
    run_dir = tmp_path / "run"
    shutil.copytree(recorded_dir, run_dir)
    done = call(tnapf_sim, ["report", run_dir, "--table1", t1], capsys)
    assert done.returncode == 0, done.stderr
    report = (run_dir / "report.md").read_text()
    assert "## Table 3" in report and "](paths.png)" in report and "figure11_effects" in report
    assert "options changed" not in report
    summary = json.loads((t1 / "table1.json").read_text())
    summary["config"]["tnapf_options"] = {"heuristic": "octile"}
    (t1 / "table1.json").write_text(json.dumps(summary))
    # python -m tnapf_sim.report itself, as a process: the module's entry point and exit status
    cmd = [sys.executable, "-m", "tnapf_sim.report", str(run_dir), "--table1", str(t1)]
    refused = subprocess.run(cmd, capture_output=True, text=True)
    assert refused.returncode == 2 and "--overwrite" in refused.stderr  # an earlier report is kept
    assert call(tnapf_sim, ["report", run_dir, "--table1", t1, "--overwrite"], capsys).returncode == 0
    assert "TNAPF options changed from the paper's: heuristic=octile." in (run_dir / "report.md").read_text()

"""What --overwrite removes after a run has written its files (cli.common.write_outputs): the
earlier run's outputs that this run did not write, and nothing else."""

import os

from tnapf_sim.cli.common import check_out, write_outputs

PRODUCES = ("metrics.json", "map.yaml", "figure10_ratio*.png", "trajectories/")


def earlier_run(out):
    (out / "trajectories").mkdir(parents=True)
    for name in ("metrics.json", "map.yaml", "figure10_ratio0.15.png", "figure10_ratio0.35.png"):
        (out / name).write_text("earlier")
    for name in ("mapping_truth.tum", "astar_truth.tum", "notes.txt", ".run.mcap.x1y2.tmp"):
        (out / "trajectories" / name).write_text("earlier")
    (out / "trajectories" / "plots").mkdir()
    (out / "trajectories" / "plots" / "a.tum").write_text("the user's")
    (out / "own.txt").write_text("the user's")


def test_overwrite_removes_the_earlier_outputs_not_written_again_and_nothing_else(tmp_path):
    out = tmp_path / "run"
    earlier_run(out)
    (tmp_path / "given.yaml").write_text("a map read by the run")
    os.symlink(tmp_path / "given.yaml", out / "map.yaml.link")
    check_out(out, PRODUCES, overwrite=True)
    files = {
        out / "metrics.json": "new",
        out / "figure10_ratio0.15.png": b"new",
        out / "trajectories" / "astar_truth.tum": "new",
    }
    write_outputs(out, PRODUCES, files, inputs=[out / "map.yaml"])
    assert sorted(p.name for p in out.iterdir()) == [
        "figure10_ratio0.15.png", "map.yaml", "map.yaml.link", "metrics.json", "own.txt", "trajectories",
    ]  # fmt: skip
    # in trajectories/: the .tum files this run did not write go; a note, a log's temporary file
    # and a subfolder stay
    left = sorted(p.name for p in (out / "trajectories").iterdir())
    assert left == [".run.mcap.x1y2.tmp", "astar_truth.tum", "notes.txt", "plots"]
    assert (out / "trajectories" / "plots" / "a.tum").read_text() == "the user's"
    assert (out / "metrics.json").read_text() == "new"


def test_a_linked_trajectories_folder_is_left_alone(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "important.tum").write_text("the user's")
    out = tmp_path / "run"
    out.mkdir()
    os.symlink(mine, out / "trajectories")
    write_outputs(out, PRODUCES, {out / "metrics.json": "new"})
    assert (mine / "important.tum").read_text() == "the user's"


def test_a_family_of_figures_counts_as_earlier_outputs(tmp_path):
    import pytest

    from tnapf_sim.errors import TnapfError

    (tmp_path / "figure10_ratio0.25.png").write_text("earlier")
    with pytest.raises(TnapfError, match=r"already holds an earlier run's figure10_ratio\*\.png"):
        check_out(tmp_path, PRODUCES, overwrite=False)

"""A run's saved map replayed with ``run --map`` drives as the run did: the map's files carry
gmapping-lite's surface points, so the replay's scan matcher measures from the same walls."""

import json

from tests.conftest import call
from tnapf_sim.cli.run import main as run_main
from tnapf_sim.grid.rosmap import load_map


def test_the_saved_map_replays_the_runs_drive_exactly(tmp_path, corridor_run_dir, capsys):
    folder = corridor_run_dir / "run"
    assert load_map(folder / "map.yaml").surface is not None
    out = tmp_path / "replay"
    argv = ["--map", folder / "map.yaml", "--seed", "0", "--planners", "astar", "--out", out]
    done = call(run_main, argv, capsys)
    assert done.returncode == 0, done.stderr
    ran = json.loads((folder / "metrics.json").read_text())["planners"]["astar"]
    replayed = json.loads((out / "metrics.json").read_text())["planners"]["astar"]
    assert replayed["path_length_cm"] == ran["path_length_cm"]
    # every figure of the drive (none is the machine's clock); from cell centres the mean
    # localisation error was 2.3 cm against the run's 1.7
    assert replayed["drive"] == ran["drive"]

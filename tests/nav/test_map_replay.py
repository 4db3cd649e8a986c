"""A run's saved map replayed with ``run --map`` drives as the run did: the map's files carry
gmapping-lite's surface points, so the replay's scan matcher measures from the same walls. The
replay goes into the run's own folder with --overwrite, which keeps the map it reads."""

import json
import shutil

from tests.conftest import call
from tnapf_sim.cli.run import main as run_main
from tnapf_sim.grid.rosmap import load_map


def test_the_saved_map_replays_the_runs_drive_exactly(tmp_path, corridor_run_dir, capsys):
    folder = tmp_path / "run"
    shutil.copytree(corridor_run_dir / "run", folder)
    assert load_map(folder / "map.yaml").surface is not None
    ran = json.loads((folder / "metrics.json").read_text())["planners"]["astar"]
    argv = [
        "--map",
        folder / "map.yaml",
        "--seed",
        "0",
        "--planners",
        "astar",
        "--out",
        folder,
        "--overwrite",
    ]
    done = call(run_main, argv, capsys)
    assert done.returncode == 0, done.stderr
    replayed = json.loads((folder / "metrics.json").read_text())["planners"]["astar"]
    assert replayed["path_length_cm"] == ran["path_length_cm"]
    # every figure of the drive (none is the machine's clock); from cell centres the mean
    # localisation error was 2.3 cm against the run's 1.7
    assert replayed["drive"] == ran["drive"]
    # the map read is kept; what only the mapping run wrote is gone with --overwrite
    assert {"map.yaml", "map.pgm", "map.surface.npy"} <= {p.name for p in folder.iterdir()}
    assert not (folder / "mapping.png").exists()
    assert sorted(p.name for p in (folder / "trajectories").iterdir()) == [
        "astar_estimate.tum",
        "astar_truth.tum",
    ]

"""tnapf-sim mapping on a route too short for any filter update: figures it cannot give are n/a."""

import json
import subprocess
import sys

from tests.conftest import ROOT


def test_a_route_with_no_filter_update_prints_na_not_a_traceback(tmp_path):
    world = (ROOT / "worlds" / "u_trap.yaml").read_text()
    world = world[: world.index("mapping_route:")] + "mapping_route:\n  - [0.7, 2.0]\n  - [0.75, 2.0]\n"
    path = tmp_path / "still.yaml"
    path.write_text(world)
    out = tmp_path / "m"
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "mapping", "--world", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert (
        "Traceback" not in done.stderr
        and "0 updates" in done.stdout
        and "median update n/a ms" in done.stdout
    )
    assert json.loads((out / "quality.json").read_text())["update_ms_median"] is None

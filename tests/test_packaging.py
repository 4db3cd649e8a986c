"""A plain (non-editable) wheel carries robots/, worlds/ and campaigns/ and finds them from anywhere."""

import os
import subprocess
import sys
import zipfile

from tests.conftest import ROOT


def test_wheel_ships_data_and_finds_it_outside_the_checkout(tmp_path):
    wheels = tmp_path / "wheels"
    # without the precompiled kernels (a minute of compiling; tests/test_build_hook.py and
    # tests/test_precompile.py check that part), which the switch leaves out
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
        check=True,
        capture_output=True,
        env={**os.environ, "TNAPF_SIM_PRECOMPILE": "0"},
    )
    (wheel,) = wheels.glob("tnapf_sim-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert not [p for p in names if p.endswith((".nbi", ".nbc"))]
    for d in ("robots", "worlds", "campaigns"):
        shipped = {p.split(f"_data/{d}/", 1)[1] for p in names if f"tnapf_sim/_data/{d}/" in p}
        expected = {str(p.relative_to(ROOT / d)) for p in (ROOT / d).rglob("*") if p.is_file()}
        assert shipped == expected and shipped
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
        check=True,
        capture_output=True,
    )
    code = (
        "import tnapf_sim.resources as r; print(r.data_dir('worlds')); print(r.__file__)\n"
        "from tnapf_sim.world import load_world, resolve_world\n"
        "from tnapf_sim.sim import Simulation\n"
        "from tnapf_sim.cli.campaign import load_campaign\n"
        "print(load_campaign(None, 1, ['corridor'], ['doors_closed']).source)\n"
        "with Simulation(load_world(resolve_world('corridor'))) as sim: print(sim.last_scan.scan.valid.sum())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(site), "PATH": ""},
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert out[0].startswith(str(site)) and out[1].startswith(str(site))
    assert out[2].startswith(str(site)) and out[2].endswith("campaigns/robustness.yaml")  # the default spec
    assert int(out[-1]) > 300  # the installed URDF and world load and the lidar sees the walls

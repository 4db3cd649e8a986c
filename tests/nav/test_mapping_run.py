"""gmapping-lite on the simulated corridor: the issue's quality floors, determinism and the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from tnapf_sim.grid.rosmap import load_map
from tnapf_sim.nav.mapping_run import run_mapping
from tnapf_sim.sim import OdometryConfig, SimConfig
from tnapf_sim.slam import GmappingConfig
from tnapf_sim.world import load_world, resolve_world

SEEDS = range(5)


@pytest.fixture(scope="module")
def corridor():
    return load_world(resolve_world("corridor"))


@pytest.fixture(scope="module")
def default_runs(corridor):
    return [run_mapping(corridor, seed=s) for s in SEEDS]


def test_default_noise_floors_over_five_seeds(default_runs):
    for run in default_runs:
        q = run.quality
        assert run.finished and run.collisions == 0
        assert q["occupied_f1"] >= 0.90
        assert q["ate_m"] <= 0.05
        assert q["ate_m"] < q["odometry_ate_m"]
        assert q["updates"] >= 25  # about one per 0.5 m of the 14 m route
        assert len(run.estimate) == len(run.truth_poses) == len(run.odometry) == q["updates"] + 1


def test_ten_times_the_odometry_noise_still_beats_raw_odometry(corridor):
    base = OdometryConfig()
    noisy = SimConfig(
        odometry=OdometryConfig(
            wheel_noise=10 * base.wheel_noise, wheel_scale_error=tuple(10 * e for e in base.wheel_scale_error)
        )
    )
    for seed in SEEDS:
        q = run_mapping(
            corridor, seed=seed, sim_config=noisy, slam_config=GmappingConfig().scaled_noise(10)
        ).quality
        # raw odometry is metres off by the end of the loop; the filter stays within centimetres
        assert q["ate_m"] < q["odometry_ate_m"] / 10


def test_same_seed_gives_the_same_map_and_trajectory_in_another_process(default_runs, corridor_run_dir):
    # the session's corridor run (README's first command, seed 0, every default) mapped in its
    # own command: the same map cell for cell, and the same SLAM trajectory to its file's 1e-9 m
    grid = load_map(corridor_run_dir / "run" / "map.yaml")
    ours = default_runs[0]
    assert grid.resolution == ours.grid.resolution and grid.origin == ours.grid.origin
    assert np.array_equal(grid.cells, ours.grid.cells)
    rows = np.loadtxt(corridor_run_dir / "run" / "trajectories" / "mapping_slam.tum")
    assert rows.shape[0] == len(ours.estimate)
    assert np.allclose(rows[:, 1:3], ours.estimate[:, :2], rtol=0, atol=2e-9)


def test_mapping_cli_writes_a_ros_map_and_quality(tmp_path):
    out = tmp_path / "office"
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.mapping", "--world", "office", "--out", str(out), "--seed", "2"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "occupied F1" in done.stdout
    report = json.loads((out / "quality.json").read_text())
    assert report["world"] == "office" and report["seed"] == 2 and report["route_finished"]
    assert report["quality"]["occupied_f1"] >= 0.9 and report["gmapping"]["particles"] == 30
    grid = load_map(out / "map.yaml")
    assert grid.shape == tuple(report["shape"]) and grid.occupied.any() and grid.free.any()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--world", "coridor"], "unknown world 'coridor'"),
        (["--param", "particle=3"], "did you mean 'particles'?"),
        (["--param", "srr=-1"], "srr must be a non-negative number"),
        (["--odometry-noise", "nan"], "--odometry-noise must be a non-negative number, got nan"),
    ],
)
def test_mapping_cli_errors_are_one_line_and_write_nothing(tmp_path, args, message):
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.mapping", "--out", str(out), *args], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_route_through_a_wall_ends_when_the_robot_stalls_and_the_run_says_so():
    from dataclasses import replace

    from tnapf_sim.nav.metrics import MapMetrics
    from tnapf_sim.nav.pipeline import _built_map_metrics

    # from u_trap's start straight east, through the back of its U, to the goal side
    world = load_world(resolve_world("u_trap"))
    world = replace(world, mapping_route=((0.7, 2.0), (4.4, 2.0), (4.4, 0.5)))
    result = run_mapping(world, seed=0)
    assert not result.finished and result.collisions > 0
    # pressed against the U within seconds, it stopped 30 s later, not at the 900 s bound
    assert 30.0 < result.sim_seconds < 45.0, result.sim_seconds
    metrics = _built_map_metrics(result)
    assert isinstance(metrics, MapMetrics)
    assert metrics.route_finished is False and metrics.mapping_collisions == result.collisions

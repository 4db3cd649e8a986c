"""scripts/mapping_accuracy.py: its distribution line worked by hand, a world that cannot be
mapped kept as a finding, and bad arguments refused in one line before any world is mapped."""

import subprocess
import sys

import pytest

from tests.conftest import ROOT, script


@pytest.fixture(scope="module")
def acc():
    return script("mapping_accuracy")


def test_the_summary_is_the_distribution_and_names_the_worst_world(acc):
    rows = [{"world": f"rooms:{i}", "final_error_m": e} for i, e in enumerate([0.01, 0.04, 0.02, 0.03])]
    # numpy's linear percentiles of 1, 2, 3, 4 cm: median 2.5; p90 at rank 2.7 -> 3.7; p99 -> 3.97
    assert acc.summary(rows, "final_error_m") == "2.5 / 3.7 / 4.0 / 4.0 cm (rooms:1)"


def test_param_reaches_the_filter(acc, monkeypatch):
    import tnapf_sim.nav.mapping_run as mapping_run

    seen = []

    def fake_run_mapping(world, seed, slam_config):
        seen.append((world.name, seed, slam_config.sigma, slam_config.kernelSize))
        raise RuntimeError("stopped after the configuration")

    monkeypatch.setattr(mapping_run, "run_mapping", fake_run_mapping)
    row = acc.map_one(("rooms:3", 5, {"sigma": 0.05, "kernelSize": 1}))
    assert row["error"] == "RuntimeError: stopped after the configuration"
    assert len(seen) == 1 and seen[0][1:] == (5, 0.05, 1)


def test_a_world_that_cannot_be_mapped_is_a_row_with_its_error(acc):
    row = acc.map_one(("barn:1?fil=0.3", 0, {}))
    assert row == {"world": "barn:1?fil=0.3", "error": row["error"]} and "did you mean 'fill'" in row["error"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--families", "roms"], "--families: unknown roms; known: barn, rooms, clutter"),
        (["--seeds", "x"], "--seeds: seeds 'x': expected N, N-M or a comma-separated list of them"),
        (["--out", "/nonexistent-folder/rows.json"], "--out /nonexistent-folder/rows.json: no folder"),
        (["--workers", "0"], "argument --workers: expected a whole number from 1, got '0'"),
        (["--mapping-seed", "-1"], "argument --mapping-seed: expected a whole number from 0, got '-1'"),
        (["--param", "sigmaa=0.05"], "--param: unknown gmapping parameter 'sigmaa'; did you mean 'sigma'?"),
        (["--param", "sigma=0"], "--param: gmapping.sigma must be a positive number, got 0"),
    ],
)
def test_bad_arguments_are_one_line_and_a_nonzero_exit(args, message):
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "mapping_accuracy.py"), *args],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode != 0 and message in done.stderr.strip().splitlines()[-1]
    assert "Traceback" not in done.stderr and done.stdout == ""

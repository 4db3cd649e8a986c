"""Bad input a new user gives each command, through ``main(argv)`` in this process: one line on
standard error naming the flag or the file, exit status 2, before any work, nothing left behind."""

from __future__ import annotations

import json
import os
import warnings

import numpy as np
import pytest

from tnapf_sim.cli import main as tnapf_sim
from tnapf_sim.cli.common import check_out, check_out_file, worker_count
from tnapf_sim.errors import TnapfError
from tnapf_sim.grid.costmap import inflation_cost


def one_error(capsys, argv, starts: str) -> str:
    """Run ``tnapf-sim ARGV``; it must fail with exit 2 and one stderr line that starts so."""
    code = tnapf_sim(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2, err
    errors = [line for line in err if ": error: " in line]
    assert len(errors) == 1 and "Traceback" not in "\n".join(err), err
    assert errors[0].startswith(starts), errors[0]
    return errors[0]


def nothing_new(folder, before: set) -> None:
    assert {p.name for p in folder.iterdir()} == before


# -- output paths, checked before any work ---------------------------------------------------------


@pytest.mark.parametrize(
    ("flag", "name", "suffix"), [("--log", "run.mcap", ".mcap"), ("--record", "run.mp4", ".mp4")]
)
def test_a_folder_named_as_a_run_output_file_is_refused_before_the_run(capsys, tmp_path, flag, name, suffix):
    (tmp_path / name).mkdir()
    before = {p.name for p in tmp_path.iterdir()}
    line = one_error(
        capsys,
        ["run", flag, str(tmp_path / name), "--overwrite", "--out", str(tmp_path / "out")],
        f"run: error: {flag} {tmp_path / name}: is a folder",
    )
    assert "--out" not in line
    nothing_new(tmp_path, before)  # no .tmp file, no out folder
    one_error(
        capsys,
        ["run", flag, str(tmp_path / "run.txt"), "--out", str(tmp_path / "out")],
        f"run: error: {flag} {tmp_path / 'run.txt'}: expected a file name ending in {suffix}",
    )


def test_an_existing_output_file_is_refused_by_its_own_flag_without_overwrite(capsys, tmp_path):
    (tmp_path / "run.mcap").write_text("earlier")
    one_error(
        capsys,
        ["run", "--log", str(tmp_path / "run.mcap"), "--out", str(tmp_path / "out")],
        f"run: error: --log {tmp_path / 'run.mcap'} exists; pass --overwrite",
    )
    assert (tmp_path / "run.mcap").read_text() == "earlier"


def test_report_out_checks_its_file_before_reading_anything(capsys, tmp_path):
    (tmp_path / "report.md").mkdir()
    one_error(
        capsys,
        ["report", str(tmp_path), "--out", str(tmp_path / "report.md"), "--overwrite"],
        f"report: error: --out {tmp_path / 'report.md'}: is a folder",
    )


def test_report_on_metrics_without_a_world_names_the_file_and_the_key(capsys, tmp_path):
    (tmp_path / "metrics.json").write_text(json.dumps({"seed": 0, "planners": {}}))
    one_error(
        capsys,
        ["report", str(tmp_path)],
        f"report: error: {tmp_path / 'metrics.json'}: not written by tnapf-sim run (no 'world' key)",
    )
    (tmp_path / "metrics.json").write_text(json.dumps({"world": "corridor", "seed": 0, "planners": {"x": 1}}))
    one_error(
        capsys, ["report", str(tmp_path)], f"report: error: {tmp_path / 'metrics.json'}: not a complete run's"
    )
    assert not (tmp_path / "report.md").exists()


def test_check_out_refuses_an_earlier_output_of_the_other_kind_even_with_overwrite(tmp_path):
    (tmp_path / "metrics.json").mkdir()
    with pytest.raises(TnapfError, match=r"metrics.json is a folder, where this command writes a file"):
        check_out(tmp_path, ("metrics.json", "trajectories/"), overwrite=True)
    (tmp_path / "metrics.json").rmdir()
    (tmp_path / "trajectories").write_text("")
    with pytest.raises(TnapfError, match=r"trajectories is a file, where this command writes a folder"):
        check_out(tmp_path, ("metrics.json", "trajectories/"), overwrite=True)
    with pytest.raises(TnapfError, match=r"^--log .*: cannot write in|^--log .* is not a folder"):
        check_out_file(tmp_path / "trajectories" / "x.mcap", "--log", overwrite=False)


# -- values that make no sense ---------------------------------------------------------------------


def test_a_negative_seed_is_refused_by_its_flag_before_mapping(capsys, tmp_path):
    one_error(
        capsys, ["run", "--seed", "-5", "--out", str(tmp_path / "o")], "run: error: --seed must be at least 0"
    )
    one_error(
        capsys, ["table1", "--seed", "-5", "--out", str(tmp_path / "o")], "table1: error: --seed must be >= 0"
    )
    for argv, line in (
        (["--seed", "-5"], "argument --seed: expected a non-negative integer, got '-5'"),
        (["--input", "x.log", "--extent=5,5,1,1"], "argument --extent: expected XMIN < XMAX and YMIN < YMAX"),
    ):
        with pytest.raises(SystemExit) as done:  # argparse's own refusal, before mapping starts
            tnapf_sim(["mapping", *argv, "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert done.value.code == 2 and f"tnapf-sim mapping: error: {line}" in err, err
    (tmp_path / "run.yaml").write_text("seed: -5\n")
    line = one_error(
        capsys, ["run", "--config", str(tmp_path / "run.yaml"), "--out", str(tmp_path / "o")], "run: error: "
    )
    assert "seed must be at least 0, got -5" in line


def test_an_inflation_that_covers_the_start_is_refused_before_mapping(capsys, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning leaks out either
        line = one_error(
            capsys,
            ["run", "--footprint-padding", "100", "--inflation", "200", "--out", str(tmp_path / "o")],
            "run: error: --footprint-padding and --inflation: the inscribed radius 100.176 m reaches",
        )
    assert "inside the inflated obstacles" in line
    one_error(
        capsys,
        ["run", "--inflation", "0.2", "--out", str(tmp_path / "o")],
        "run: error: --inflation: costmap.inflation_radius 0.2 m is below the inscribed radius 0.25 m",
    )
    (tmp_path / "run.yaml").write_text(
        "navigation: {costmap: {footprint_padding: 2.0, inflation_radius: 3}}\n"
    )
    one_error(
        capsys,
        ["run", "--config", str(tmp_path / "run.yaml"), "--out", str(tmp_path / "o")],
        "run: error: navigation.costmap: the inscribed radius 2.176 m",
    )
    assert not (tmp_path / "o").exists()


def test_inflation_costs_of_a_large_radius_do_not_overflow():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        costs = inflation_cost(np.array([0.0, 0.05, 50.0, 100.5, 101.0]), 100.0, 10.0)
    assert costs.tolist() == [254, 253, 253, int(252 * np.exp(-5.0)), 0]


def test_table1_blob_size_and_planner_names_are_checked_with_suggestions(capsys, tmp_path):
    one_error(
        capsys,
        ["table1", "--blob-size", "-1", "--out", str(tmp_path / "o")],
        "table1: error: --blob-size must be",
    )
    line = one_error(
        capsys,
        ["table1", "--planners", "jsp", "--out", str(tmp_path / "o")],
        "table1: error: --planners: unknown planner 'jsp'",
    )
    assert line.endswith("did you mean 'jps'?")


def test_settings_refused_once_the_run_is_put_together_name_the_file_they_came_from(capsys, tmp_path):
    out = str(tmp_path / "o")
    for text, key in (
        (
            "navigation: {controller_plugin: dwb, controller_params: {vx_sample: 10}}",
            "navigation.controller_params",
        ),
        ("planner_options: {tnapf: {heuristc: octile}}", "planner 'tnapf' has no option 'heuristc'"),
        ("faults: {events: [{at_s: 1, close: door_x}]}", "faults.events[0].close: corridor has no door"),
    ):
        (tmp_path / "run.yaml").write_text(text + "\n")
        one_error(capsys, ["run", "--config", str(tmp_path / "run.yaml"), "--out", out],
                  f"run: error: {tmp_path / 'run.yaml'}: {key}")  # fmt: skip
    (tmp_path / "faults.yaml").write_text("faults: {events: [{at_s: 1, close: door_x}]}\n")
    one_error(capsys, ["run", "--faults", str(tmp_path / "faults.yaml"), "--out", out],
              f"run: error: {tmp_path / 'faults.yaml'}: faults.events[0].close")  # fmt: skip
    # given by a flag, it is the flag's
    one_error(capsys, ["run", "--planner-option", "tnapf.heuristc=octile", "--out", out],
              "run: error: planner 'tnapf' has no option 'heuristc'")  # fmt: skip
    assert not (tmp_path / "o").exists()


def test_a_ratio_given_twice_is_refused_rather_than_merged_into_one_group(capsys, tmp_path):
    # each ratio is a group of maps, a table row and a figure: a second 0.2 made one of 6 maps,
    # printed twice, and overwrote the first's figure
    one_error(
        capsys,
        ["table1", "--maps", "3", "--ratios", "0.2,0.25,0.2", "--out", str(tmp_path / "o")],
        "table1: error: --ratios must differ, got 0.2 more than once",
    )
    (tmp_path / "spec.yaml").write_text("experiment: table1\nmaps: 4\nratios: [0.15, 0.15]\n")
    line = one_error(
        capsys,
        ["sweep", str(tmp_path / "spec.yaml"), "--out", str(tmp_path / "o")],
        "sweep: error: ",
    )
    assert line.endswith("ratios must differ, got 0.15 more than once")
    assert not (tmp_path / "o").exists()


# -- messages --------------------------------------------------------------------------------------


def test_a_malformed_config_is_one_line_with_the_file_line_and_column(capsys, tmp_path):
    bad = tmp_path / "run.yaml"
    bad.write_text("world: corridor\nnavigation: {smoothing: shortcut\nseed: 1\n")
    one_error(
        capsys,
        ["run", "--config", str(bad), "--out", str(tmp_path / "o")],
        f"run: error: {bad}: not valid YAML at line ",
    )
    binary = tmp_path / "run.bin"
    binary.write_bytes(bytes(range(256)))
    one_error(
        capsys,
        ["run", "--config", str(binary), "--out", str(tmp_path / "o")],
        f"run: error: {binary}: not a text file",
    )
    one_error(
        capsys,
        ["run", "--config", str(tmp_path), "--out", str(tmp_path / "o")],
        f"run: error: {tmp_path}: is a folder",
    )


def test_an_empty_faults_file_says_it_is_empty(capsys, tmp_path):
    empty = tmp_path / "faults.yaml"
    empty.write_text("")
    one_error(
        capsys,
        ["run", "--faults", str(empty), "--out", str(tmp_path / "o")],
        f"run: error: {empty}: expected one top-level key 'faults:', found an empty file",
    )
    empty.write_text("lidar: {dropout: 0.2}\n")
    line = one_error(capsys, ["run", "--faults", str(empty), "--out", str(tmp_path / "o")], "run: error: ")
    assert line.endswith("expected one top-level key 'faults:', found keys lidar")


def test_version_is_the_installed_distributions(capsys):
    from importlib.metadata import version

    assert tnapf_sim(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"tnapf-sim {version('tnapf_sim')}"


# -- resources -------------------------------------------------------------------------------------


def test_workers_are_capped_at_the_jobs_and_warned_above_the_cores(capsys):
    cores = os.cpu_count() or 1
    assert worker_count("run", 64, 2) == 2
    err = capsys.readouterr().err
    assert f"--workers 64 is more than this machine's {cores} cores" in err
    assert "--workers 64 capped at 2, the number of jobs" in err
    assert worker_count("run", 1, 5) == 1 and capsys.readouterr().err == ""


def test_jobs_are_drawn_as_the_runner_needs_them_not_all_first():
    from tnapf_sim.experiments.table1 import Table1Config, job_count, table1_jobs
    from tnapf_sim.sweep.runner import run_jobs

    huge = Table1Config(maps=10**9, seed=3, repeats=1, workers=1)
    assert job_count(huge) == 3 * 20_000_000
    assert next(table1_jobs(huge)).params["maps"] == [0, 50]  # made one at a time, at once
    jobs = list(table1_jobs(Table1Config(maps=2, seed=3, repeats=1, ratios=(0.25,)), chunk=1))
    order = []

    def lazily():
        for job in jobs:
            order.append(("drawn", job.key))
            yield job

    outcome = run_jobs(lazily(), on_record=lambda rec, _: order.append(("ran", rec["key"])))
    keys = [job.key for job in jobs]
    assert order == [("drawn", keys[0]), ("ran", keys[0]), ("drawn", keys[1]), ("ran", keys[1])]
    assert [r["records"][0]["map"] for r in outcome.results()] == [0, 1]


@pytest.mark.parametrize(("flag", "name"), [("--record", "run.mp4"), ("--log", "run.mcap")])
def test_an_output_file_on_a_read_only_file_system_is_refused_by_its_own_flag(capsys, tmp_path, flag, name):
    # /proc cannot take a new file, even for root (a permission check would pass root)
    line = one_error(
        capsys,
        ["run", flag, f"/proc/{name}", "--out", str(tmp_path / "o")],
        f"run: error: {flag} /proc/{name}: cannot write in /proc",
    )
    assert "--out" not in line
    assert not (tmp_path / "o").exists()

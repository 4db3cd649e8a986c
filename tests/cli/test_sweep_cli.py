"""``tnapf-sim sweep`` as users run it: a navigation study on the embedded cluster, resumed; a Table 1
study on a real ``dask scheduler`` / ``dask worker`` pair; bad specs; Ctrl-C; the report.

The commands run through ``main(argv)`` in this process; Ctrl-C is sent to a command of its own."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from tests.conftest import ROOT, tnapf_sim
from tnapf_sim.experiments.spec import load_spec
from tnapf_sim.sweep.jobs import WALL_CLOCK_COLUMNS


def sweep(*args):
    """``tnapf-sim sweep ARGS...`` through ``main(argv)`` in this process (its Dask workers are
    processes of their own, as on the command line)."""
    return tnapf_sim("sweep", *args)


def rows_without_timings(path: Path) -> list[dict]:
    rows = pq.read_table(path).to_pylist()
    return [{k: v for k, v in r.items() if k not in WALL_CLOCK_COLUMNS | {"job_seconds"}} for r in rows]


NAVIGATION = {
    "experiment": "navigation",
    "worlds": ["corridor"],
    "planners": ["tnapf"],
    "seeds": {"start": 0, "count": 2},
    "config": {"navigation": {"planning_repeats": 1}},
}
TABLE1 = {"experiment": "table1", "maps": 6, "chunk": 2, "repeats": 1, "ratios": [0.15, 0.35]}


@pytest.fixture(scope="module")
def navigation_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    spec = folder / "spec.yaml"
    spec.write_text(yaml.safe_dump(NAVIGATION))
    done = sweep(spec, "--out", folder / "out", "--workers", "2")
    return spec, folder / "out", done


@pytest.mark.slow
def test_a_navigation_study_writes_its_table_summary_and_spec(
    navigation_study, tmp_path, capsys, monkeypatch, shared
):
    spec, out, done = navigation_study
    assert done.returncode == 0, done.stderr
    assert "2 jobs: 2 done, 0 failed, 0 skipped" in done.stdout
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [(r["world"], r["seed"], r["planner"]) for r in rows] == [
        ("corridor", 0, "tnapf"),
        ("corridor", 1, "tnapf"),
    ]
    for column in ("reached_goal", "collisions", "path_length_cm", "nodes_searched", "nodes_paper",
                   "final_position_error_m", "planning_time_s", "reason", "options", "faults"):  # fmt: skip
        assert column in rows[0], column
    summary = json.loads((out / "summary.json").read_text())
    (group,) = summary["groups"]
    assert group["count"] == 2 and group["success_rate"] == 1.0 and group["failed_jobs"] == 0
    assert yaml.safe_load((out / "spec.yaml").read_text()) == NAVIGATION

    # the figures are those of `run` with the same seeds (one code path, and 1 worker == 2 workers)
    # (docs/algorithm.md runs the same command: it runs once, see tests/docs/doc_commands.py)
    from tests.docs.doc_commands import DocCommand, plan, run_session

    command = plan(DocCommand("tests/cli/test_sweep_cli.py", 0, "tnapf-sim run --planners tnapf --seeds 2"))
    assert command.argv == ["run", "--planners", "tnapf", "--seeds", "2"]
    # run repeats its timing 5 times, the study once: timings apart, the runs are the same
    problems = run_session([command], tmp_path, capsys, monkeypatch, shared)
    assert not problems, problems
    runs = json.loads((tmp_path / "out" / "run" / "metrics.json").read_text())["runs"]
    for row, run in zip(rows, runs, strict=True):
        entry = run["planners"]["tnapf"]
        assert row["path_length_cm"] == entry["path_length_cm"]
        assert row["nodes_paper"] == entry["nodes_paper"]
        assert row["final_position_error_m"] == entry["drive"]["final_position_error_m"]
        assert row["collisions"] == entry["drive"]["collisions"]


@pytest.mark.slow
def test_rerunning_the_same_spec_skips_what_is_done_and_report_prints_it(navigation_study):
    spec, out, _ = navigation_study
    before = rows_without_timings(out / "results.parquet")
    again = sweep(spec, "--out", out, "--workers", "2")
    assert again.returncode == 0, again.stderr
    assert "skipped 2 job(s)" in again.stderr and "2 jobs: 0 done, 0 failed, 2 skipped" in again.stdout
    assert rows_without_timings(out / "results.parquet") == before
    report = sweep("--report", out)
    assert report.returncode == 0 and "corridor" in report.stdout and "tnapf" in report.stdout


def test_a_bad_spec_is_one_line_and_leaves_nothing(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text(yaml.safe_dump({**NAVIGATION, "seeds": {"count": 0}}))
    done = sweep(spec, "--out", tmp_path / "out")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"sweep: error: {spec}: seeds.count: expected an integer >= 1, got 0"
    ]
    assert not (tmp_path / "out").exists()
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(TABLE1))
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "spec.yaml").write_text(yaml.safe_dump(NAVIGATION))
    refused = sweep(other, "--out", tmp_path / "taken")
    assert refused.returncode == 2 and "holds a study of another spec" in refused.stderr
    assert sweep("--report", tmp_path).returncode == 2


def _start(args, log):
    return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=log, stderr=subprocess.STDOUT)


@pytest.mark.slow
def test_a_study_on_a_real_scheduler_and_worker_gives_the_embedded_clusters_results(tmp_path):
    spec = tmp_path / "t1.yaml"
    spec.write_text(yaml.safe_dump(TABLE1))
    local = sweep(spec, "--out", tmp_path / "local", "--workers", "2")
    assert local.returncode == 0, local.stderr
    address_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")  # noqa: SIM115 - closed below, after the processes
    scheduler = _start(["scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                        "--scheduler-file", address_file], log)  # fmt: skip
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not address_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(address_file.read_text())["address"]
        worker = _start(["worker", address, "--nthreads", "1", "--no-dashboard"], log)
        remote = sweep(spec, "--out", tmp_path / "remote", "--scheduler", address)
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                proc.send_signal(signal.SIGINT)
        for proc in (worker, scheduler):
            if proc is not None:
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
        log.close()
    assert remote.returncode == 0, remote.stderr + (tmp_path / "dask.log").read_text()[-2000:]
    assert f"on {address}" in remote.stderr
    assert rows_without_timings(tmp_path / "remote" / "results.parquet") == rows_without_timings(
        tmp_path / "local" / "results.parquet"
    )


@pytest.mark.slow
def test_ctrl_c_keeps_the_finished_jobs_and_a_rerun_completes_the_study(tmp_path):
    spec = tmp_path / "spec.yaml"
    # 5 jobs of 20 Table 1 maps of 150 x 150, about a second each on one worker: the Ctrl-C
    # lands after the first and well before the last
    spec.write_text(
        yaml.safe_dump({**TABLE1, "maps": 100, "chunk": 20, "size": 150, "ratios": [0.25], "repeats": 3})
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tnapf_sim.cli", "sweep", spec, "--out", out, "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={k: v for k, v in os.environ.items() if k != "CI"},
    )  # fmt: skip
    deadline = time.monotonic() + 120
    line = ""
    while time.monotonic() < deadline and "1/5 jobs" not in line:
        line = proc.stderr.readline()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted; the" in err and "finished job(s) are kept" in err
    kept = json.loads((out / "summary.json").read_text())["jobs"]["done"]
    assert 1 <= kept < 5
    assert len(pq.read_table(out / "results.parquet").to_pylist()) == kept * 20 * 4  # maps x planners
    finish = sweep(spec, "--out", out, "--workers", "1")
    assert finish.returncode == 0, finish.stderr
    assert f"5 jobs: {5 - kept} done, 0 failed, {kept} skipped" in finish.stdout


def listing(folder: Path) -> dict[str, bytes | None]:
    """Every path under ``folder`` with its bytes (None for a folder): what a failed run must not change."""
    return {
        str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes() for p in sorted(folder.rglob("*"))
    }


@pytest.mark.parametrize("address", ["notanaddress", "tcp://127.0.0.1:1"])
def test_a_scheduler_that_cannot_be_reached_is_one_line_and_leaves_nothing(tmp_path, capsys, address):
    from tnapf_sim.cli.sweep import main

    spec = tmp_path / "t1.yaml"
    spec.write_text(yaml.safe_dump(TABLE1))
    before = listing(tmp_path)
    out = tmp_path / "new" / "study"  # its parent is new too: neither may be left behind
    started = time.monotonic()
    status = main([str(spec), "--out", str(out), "--scheduler", address])
    assert time.monotonic() - started < 30  # the connection attempt is bounded
    err = capsys.readouterr().err.splitlines()
    assert status == 2
    assert err[0] == f"sweep: {len(load_spec(spec).jobs)} jobs of {spec} on {address}; results in {out}"
    assert len(err) == 2 and err[1].startswith(f"sweep: error: --scheduler {address}: cannot connect (")
    assert listing(tmp_path) == before


def test_a_resumed_study_whose_scheduler_cannot_be_reached_keeps_its_files_as_they_were(tmp_path, capsys):
    from tnapf_sim.cli.sweep import main

    spec = tmp_path / "t1.yaml"
    spec.write_text(yaml.safe_dump(TABLE1))
    out = tmp_path / "out"
    (out / "jobs").mkdir(parents=True)
    (out / "spec.yaml").write_text(yaml.safe_dump(TABLE1))
    # an earlier invocation's files: whatever they hold, a run that never started leaves them be
    (out / "jobs" / f"{load_spec(spec).jobs[0].key}.json").write_text('{"status": "failed"}\n')
    (out / "results.parquet").write_bytes(b"an earlier table")
    (out / "summary.json").write_text('{"earlier": true}\n')
    before = listing(out)
    assert main([str(spec), "--out", str(out), "--scheduler", "notanaddress"]) == 2
    assert capsys.readouterr().err.splitlines()[-1].startswith("sweep: error: --scheduler notanaddress:")
    assert listing(out) == before


def test_the_usage_shows_out_as_required_with_a_spec():
    from tnapf_sim.cli.sweep import build_parser

    usage = build_parser().format_usage()
    assert usage.splitlines() == [
        "usage: tnapf-sim sweep [-h] [--workers N] [--scheduler ADDRESS] [--retries K] SPEC --out DIR",
        "       tnapf-sim sweep --report DIR",
    ]
    assert "[--out" not in build_parser().format_help()


# -- campaign: its spec by shipped name or path, its narrowing, and the same clean failure ----------

SHIPPED = ROOT / "campaigns"


def shipped_names() -> list[str]:
    return sorted(p.stem for p in SHIPPED.glob("*.yaml"))


@pytest.mark.parametrize("name", ["corridor_floors", "corridor_floors.yaml"])
def test_a_shipped_campaign_is_found_by_name_from_any_folder(tmp_path, monkeypatch, name):
    from tnapf_sim.cli.campaign import load_campaign
    from tnapf_sim.resources import data_dir

    monkeypatch.chdir(tmp_path)  # no campaigns/ here, as after a non-editable install
    spec = load_campaign(name, None, None, None)
    assert spec.source == str(data_dir("campaigns") / "corridor_floors.yaml")
    shipped = yaml.safe_load((SHIPPED / "corridor_floors.yaml").read_text())
    assert len(spec.jobs) == shipped["seeds"]["count"] * sum(
        len(axis["values"]) for axis in shipped["faults"].values()
    )


def test_a_campaign_path_is_read_as_a_path_even_with_a_shipped_name(tmp_path, monkeypatch):
    from tnapf_sim.cli.campaign import load_campaign

    own = yaml.safe_load((SHIPPED / "corridor_floors.yaml").read_text())
    own["seeds"] = {"count": 1}
    monkeypatch.chdir(tmp_path)
    Path("corridor_floors.yaml").write_text(yaml.safe_dump(own))
    spec = load_campaign("corridor_floors.yaml", None, None, None)
    assert spec.source == "corridor_floors.yaml" and len(spec.jobs) == len(own["faults"]) * 1
    (tmp_path / "mine").mkdir()
    Path("mine/spec.yaml").write_text(yaml.safe_dump(own))
    assert load_campaign("mine/spec.yaml", None, None, None).source == "mine/spec.yaml"


@pytest.mark.parametrize(
    ("given", "line"),
    [
        (
            "corridor_flors",
            "unknown campaign 'corridor_flors': not a file, nor a shipped campaign ({names}); "
            "did you mean 'corridor_floors'?",
        ),
        (
            "nothing_like_it.yaml",
            "unknown campaign 'nothing_like_it.yaml': not a file, nor a shipped campaign ({names})",
        ),
        (
            "campaigns/corridor_floors.yaml",
            "campaigns/corridor_floors.yaml: campaign spec not found; "
            "did you mean the shipped 'corridor_floors'?",
        ),
    ],
    ids=["typo", "unknown", "missing-path"],
)
def test_an_unknown_campaign_is_one_line_naming_the_shipped_ones(tmp_path, monkeypatch, capsys, given, line):
    from tnapf_sim.cli.campaign import main

    monkeypatch.chdir(tmp_path)
    assert main([given, "--out", "out"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "campaign: error: " + line.format(names=", ".join(shipped_names()))
    ]
    assert list(tmp_path.iterdir()) == []


def _corridor_only_axes() -> dict[str, list[str]]:
    faults = yaml.safe_load((SHIPPED / "robustness.yaml").read_text())["faults"]
    return {name: axis["worlds"] for name, axis in faults.items() if "worlds" in axis}


def test_a_narrowing_that_leaves_no_axis_is_refused_in_one_line(tmp_path, capsys):
    from tnapf_sim.cli.campaign import main

    axes = _corridor_only_axes()
    assert axes == {"doors_closed": ["corridor"]}  # what the lines below name
    out = tmp_path / "out"
    assert main(["--worlds", "maze", "--only", "doors_closed", "--out", str(out)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "campaign: error: --worlds maze: nothing left to run (the doors_closed axis runs on corridor only)"
    ]
    assert list(tmp_path.iterdir()) == []


def test_a_world_the_spec_does_not_have_is_refused_saying_where_to_add_it(tmp_path, capsys):
    from tnapf_sim.cli.campaign import main

    assert main(["--worlds", "barn:7", "--out", str(tmp_path / "out")]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line == (
        "campaign: error: --worlds picks among the spec's worlds (corridor, u_trap, warehouse, maze), "
        "and barn:7 is not one of them: add it to the spec's worlds: list to run it"
    )
    assert list(tmp_path.iterdir()) == []


def test_an_axis_the_narrowing_leaves_out_is_named_and_a_failed_start_leaves_nothing(tmp_path, capsys):
    from tnapf_sim.cli.campaign import main
    from tnapf_sim.resources import data_dir

    out = tmp_path / "out"
    argv = ["--worlds", "maze", "--only", "doors_closed,lidar_dropout", "--seeds", "1", "--out", str(out)]
    assert main([*argv, "--scheduler", "notanaddress"]) == 2
    err = capsys.readouterr().err.splitlines()
    dropout = yaml.safe_load((SHIPPED / "robustness.yaml").read_text())["faults"]["lidar_dropout"]
    assert err[:2] == [
        "campaign: left out the doors_closed axis: it runs on corridor only, not on --worlds maze",
        f"campaign: {len(dropout['values'])} jobs of {data_dir('campaigns') / 'robustness.yaml'} on "
        f"notanaddress; results in {out}",
    ]
    assert len(err) == 3 and err[2].startswith("campaign: error: --scheduler notanaddress: cannot connect (")
    assert list(tmp_path.iterdir()) == []

"""``tnapf-sim sweep`` as users run it: a navigation study on the embedded cluster, resumed; a Table 1
study on a real ``dask scheduler`` / ``dask worker`` pair; bad specs; Ctrl-C; the report."""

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

from tnapf_sim.experiments.campaign import WALL_CLOCK_COLUMNS


def sweep(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "sweep", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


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


def test_a_navigation_study_writes_its_table_summary_and_spec(navigation_study, tmp_path):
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
    run_out = tmp_path / "run"
    ran = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "run", "--planners", "tnapf", "--seeds", "2",
         "--out", run_out],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    # run repeats its timing 5 times, the study once: timings apart, the runs are the same
    assert ran.returncode == 0, ran.stderr
    runs = json.loads((run_out / "metrics.json").read_text())["runs"]
    for row, run in zip(rows, runs, strict=True):
        entry = run["planners"]["tnapf"]
        assert row["path_length_cm"] == entry["path_length_cm"]
        assert row["nodes_paper"] == entry["nodes_paper"]
        assert row["final_position_error_m"] == entry["drive"]["final_position_error_m"]
        assert row["collisions"] == entry["drive"]["collisions"]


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


def test_ctrl_c_keeps_the_finished_jobs_and_a_rerun_completes_the_study(tmp_path):
    spec = tmp_path / "spec.yaml"
    # Table 1 chunks of 150 x 150 maps: about 0.6 s a job
    spec.write_text(
        yaml.safe_dump({**TABLE1, "maps": 50, "chunk": 10, "size": 150, "ratios": [0.25], "repeats": 3})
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
    assert len(pq.read_table(out / "results.parquet").to_pylist()) == kept * 10 * 4  # maps x planners
    finish = sweep(spec, "--out", out, "--workers", "1")
    assert finish.returncode == 0, finish.stderr
    assert f"5 jobs: {5 - kept} done, 0 failed, {kept} skipped" in finish.stdout


def test_a_scheduler_that_cannot_be_reached_is_one_line(tmp_path):
    spec = tmp_path / "t1.yaml"
    spec.write_text(yaml.safe_dump(TABLE1))
    done = sweep(spec, "--out", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9")
    assert done.returncode == 2, done.stderr
    assert (
        done.stderr.strip()
        .splitlines()[-1]
        .startswith("sweep: error: --scheduler tcp://127.0.0.1:9: cannot connect")
    )
    assert "Traceback" not in done.stderr

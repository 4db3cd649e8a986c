"""The engine: the same results inline and on a Dask cluster, failures kept as records, resumption,
and a worker killed mid-job. Table 1 chunks are the jobs: they take a fraction of a second."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import pyarrow.parquet as pq
import pytest

from tnapf_sim.config_tree import to_data
from tnapf_sim.experiments.table1 import Table1Config, table1_jobs, table1_params
from tnapf_sim.sweep.jobs import WALL_CLOCK_COLUMNS, Job
from tnapf_sim.sweep.runner import local_cluster, run_jobs
from tnapf_sim.sweep.store import ResultStore

CFG = Table1Config(maps=6, seed=3, repeats=1, workers=1)


def without_timings(results):
    """Job results with the search times (which depend on the machine) taken out."""
    out = []
    for result in results:
        records = []
        for rec in result["records"]:
            records.append({
                k: {kk: vv for kk, vv in v.items() if kk != "search_time_s"} if isinstance(v, dict) else v
                for k, v in rec.items()
            })  # fmt: skip
        out.append(records)
    return out


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client

    cluster = local_cluster(2)
    with Client(cluster) as c:
        yield c
    cluster.close()


def test_the_same_results_inline_and_on_two_workers(client):
    jobs = list(table1_jobs(CFG, chunk=2))
    inline = run_jobs(jobs)
    dask = run_jobs(jobs, client=client)
    assert inline.counts() == dask.counts() == {"done": 9, "failed": 0, "skipped": 0, "retried": 0}
    assert list(dask.records) == [j.key for j in jobs]  # in job order, whatever order they finished in
    assert without_timings(inline.results(jobs)) == without_timings(dask.results(jobs))
    # and the same as Table 1 computed directly, map by map
    from tnapf_sim.experiments.table1 import run_map

    direct = [run_map(CFG, 0, m) for m in range(2)]
    assert without_timings([{"records": direct}]) == without_timings(inline.results(jobs[:1]))


def test_a_job_that_raises_is_a_failed_record_and_the_others_go_on(client, tmp_path):
    good = list(table1_jobs(CFG, chunk=3))[:2]
    bad = Job("table1", table1_params(to_data(CFG), 7, 0, 1))  # there is no 8th ratio
    store = ResultStore(tmp_path, "table1", {"experiment": "table1"})
    store.open()
    outcome = run_jobs([good[0], bad, good[1]], client=client, store=store)
    assert outcome.counts() == {"done": 2, "failed": 1, "skipped": 0, "retried": 0}
    record = outcome.records[bad.key]
    assert record["status"] == "failed" and record["error"].startswith("IndexError")
    summary = store.finish([good[0], bad, good[1]], outcome.records, outcome.counts())
    assert summary["jobs"] == {"total": 3, "done": 2, "failed": 1, "skipped": 0, "retried": 0}
    rows = pq.read_table(tmp_path / "results.parquet").to_pylist()
    failed = [r for r in rows if r["job_status"] == "failed"]
    assert len(failed) == 1 and failed[0]["job"] == bad.key and "IndexError" in failed[0]["error"]
    assert len(rows) == 1 + 2 * 3 * 4  # the failed job's row, and 3 maps x 4 planners per good job
    # a failed job is run again on resumption (a failure may have been the machine's)
    again = run_jobs([good[0], bad, good[1]], store=store)
    assert again.counts() == {"done": 0, "failed": 1, "skipped": 2, "retried": 0}


def test_a_rerun_runs_only_the_missing_jobs(tmp_path):
    jobs = list(table1_jobs(CFG, chunk=2))
    store = ResultStore(tmp_path, "table1", {"experiment": "table1", "maps": 6})
    store.open()
    first = run_jobs(jobs, store=store)
    store.finish(jobs, first.records, first.counts())
    before = pq.read_table(tmp_path / "results.parquet").to_pylist()
    (tmp_path / "jobs" / f"{jobs[4].key}.json").unlink()  # as if the sweep had stopped before it
    seen = []
    again = run_jobs(jobs, store=store, on_record=lambda rec, _: seen.append(rec["key"]))
    assert again.counts() == {"done": 1, "failed": 0, "skipped": 8, "retried": 0}
    assert sorted(seen) == sorted(j.key for j in jobs)  # every job reported, skipped ones too
    store.finish(jobs, again.records, again.counts())
    after = pq.read_table(tmp_path / "results.parquet").to_pylist()

    def strip(rows):
        return [{k: v for k, v in r.items() if k not in WALL_CLOCK_COLUMNS | {"job_seconds"}} for r in rows]

    assert strip(after) == strip(before)
    # records are whole JSON files, one per job, and nothing else is left in the folder
    assert sorted(p.name for p in (tmp_path / "jobs").iterdir()) == sorted(f"{j.key}.json" for j in jobs)
    assert all(
        json.loads((tmp_path / "jobs" / f"{j.key}.json").read_text())["status"] == "done" for j in jobs
    )


def test_a_folder_of_another_spec_is_refused(tmp_path):
    from tnapf_sim.errors import TnapfError

    ResultStore(tmp_path, "table1", {"experiment": "table1", "maps": 6}).open()
    ResultStore(tmp_path, "table1", {"maps": 6, "experiment": "table1"}).open()  # same spec: resumes
    with pytest.raises(TnapfError, match="holds a study of another spec"):
        ResultStore(tmp_path, "table1", {"experiment": "table1", "maps": 7}).open()


def test_abandoning_a_store_removes_only_what_its_open_created(tmp_path):
    spec = {"experiment": "table1", "maps": 6}
    fresh = ResultStore(tmp_path / "a" / "b", "table1", spec)
    fresh.open()
    assert (tmp_path / "a" / "b" / "spec.yaml").is_file()
    assert fresh.abandon() and list(tmp_path.iterdir()) == []  # the folders it made go too

    resumed = ResultStore(tmp_path / "a", "table1", spec)
    resumed.open()
    spec_bytes = (tmp_path / "a" / "spec.yaml").read_bytes()
    again = ResultStore(tmp_path / "a", "table1", spec)
    again.open()
    assert again.abandon() and (tmp_path / "a" / "spec.yaml").read_bytes() == spec_bytes

    ran = ResultStore(tmp_path / "c", "table1", spec)
    ran.open()
    ran.put({"key": "table1-x", "status": "done"})
    assert not ran.abandon()  # a job was recorded: the study stays, to be finished as usual
    assert sorted(p.name for p in (tmp_path / "c").iterdir()) == ["jobs", "spec.yaml"]

    shared = ResultStore(tmp_path / "d" / "e", "table1", spec)
    shared.open()
    (tmp_path / "d" / "other").write_text("not the store's")
    assert shared.abandon()
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["other"]


def _kill_busy_workers(client, times: int, killed: list) -> None:
    """Kill the worker running a job, ``times`` times (the nanny restarts it in between)."""
    deadline = time.monotonic() + 90
    while len(killed) < times and time.monotonic() < deadline:
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            time.sleep(0.3)  # let the job get under way
            try:
                pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)
            except Exception:  # the worker went away on its own; look again
                continue
            killed.append(busy[0])
            while busy[0] in client.scheduler_info()["workers"] and time.monotonic() < deadline:
                time.sleep(0.05)  # until the scheduler has seen it die
        time.sleep(0.05)


def _run_while_killing(jobs, workers: int, times: int, retries: int):
    from dask.distributed import Client

    cluster = local_cluster(workers)
    killed: list = []
    try:
        with Client(cluster) as client:
            client.wait_for_workers(workers)
            killer = threading.Thread(target=_kill_busy_workers, args=(client, times, killed))
            killer.start()
            outcome = run_jobs(jobs, client=client, retries=retries)
            killer.join()
    finally:
        cluster.close()
    return outcome, killed


def test_a_worker_killed_mid_job_has_its_job_retried():
    # jobs of about a second each, so that one is surely running when its worker is killed
    jobs = list(table1_jobs(Table1Config(maps=40, seed=5, repeats=3, workers=1), chunk=20))
    outcome, killed = _run_while_killing(jobs, workers=2, times=1, retries=2)
    assert len(killed) == 1
    # every job the dead worker held (the running one, and any queued behind it) was resubmitted
    assert outcome.retried >= 1
    assert outcome.counts()["done"] == len(jobs) and outcome.failed == 0
    assert without_timings(outcome.results(jobs)) == without_timings(run_jobs(jobs).results(jobs))


def test_a_job_whose_worker_keeps_dying_is_a_failed_record_after_the_retries():
    jobs = list(table1_jobs(Table1Config(maps=20, seed=5, repeats=3, ratios=(0.25,), workers=1), chunk=20))
    outcome, killed = _run_while_killing(jobs, workers=1, times=2, retries=1)
    assert len(killed) == 2
    assert outcome.counts() == {"done": 0, "failed": 1, "skipped": 0, "retried": 1}
    assert "worker died 2 time(s)" in outcome.records[jobs[0].key]["error"]

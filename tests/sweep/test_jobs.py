"""The job-kind registry: the engine runs any registered kind and summarises its rows without
knowing what it computes; a process that imported no experiment finds the built-in kinds
through their entry points."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tnapf_sim.errors import PluginError
from tnapf_sim.sweep.jobs import Job, format_summary_table, job_kind, job_rows, register_kind, summarize_rows
from tnapf_sim.sweep.runner import run_jobs


class Squares:
    """A toy kind: squares a number; fails on negatives."""

    name = "squares"
    coordinates = ("group",)
    summarised = ("square",)
    success = "ok"
    figures = (("square", "square", 1.0),)

    def run(self, params):
        if params["x"] < 0:
            raise ValueError("negative")
        return {"square": params["x"] ** 2}

    def rows(self, params, result):
        return [{"group": params["x"] % 2, "square": result["square"], "ok": True}]

    def failed_rows(self, params):
        return [{"group": params["x"] % 2, "ok": False}]


SQUARES = register_kind(Squares())


def test_the_engine_runs_summarises_and_tabulates_a_kind_it_does_not_know():
    jobs = [Job("squares", {"x": x}) for x in (1, 2, 3, -5)]
    outcome = run_jobs(jobs)
    assert outcome.done == 3 and outcome.failed == 1
    rows = [row for job in jobs for row in job_rows(job, outcome.records[job.key])]
    assert [r["job_status"] for r in rows] == ["done", "done", "done", "failed"]
    groups = {g["group"]: g for g in summarize_rows("squares", rows)}
    assert groups[1]["count"] == 3 and groups[1]["failed_jobs"] == 1
    assert groups[1]["success_rate"] == pytest.approx(2 / 3) and groups[1]["square"]["mean"] == 5.0
    assert groups[0]["square"]["mean"] == 4.0
    table = format_summary_table("squares", list(groups.values()))
    assert table.splitlines()[0].split() == ["group", "runs", "failed", "success", "square"]


def test_an_unknown_kind_is_one_line_with_the_closest_name():
    with pytest.raises(PluginError, match=r"unknown job kind 'navigaton'.*did you mean 'navigation'\?"):
        job_kind("navigaton")


def test_a_process_that_imported_no_experiment_finds_the_built_in_kinds():
    code = (
        "import sys\nfrom tnapf_sim.sweep.jobs import job_kind\n"
        "assert 'tnapf_sim.experiments.navigation' not in sys.modules\n"
        "print(job_kind('navigation').name, job_kind('table1').name)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.split() == ["navigation", "table1"], done.stderr

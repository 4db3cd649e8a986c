"""``tnapf-sim sweep``: a study of many runs from a spec, on this machine or a Dask cluster."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from tnapf_sim.cli.common import (
    INTERRUPTED,
    Progress,
    guarded,
    interactive,
    parser,
    say,
    worker_count,
)
from tnapf_sim.errors import SchedulerError, TnapfError, caused_by_ctrl_c, plural

DESCRIPTION = """\
Run every job of a study spec (worlds x planners x planner options x seeds, or Table 1's maps in
chunks) on an embedded Dask cluster of --workers processes, or on a cluster started with
`dask scheduler` / `dask worker` (--scheduler). Results go to DIR/results.parquet (one row per run
and planner) and DIR/summary.json as jobs finish; rerunning the same spec into the same DIR runs
only the jobs that are missing. See docs/sweeps.md.
"""


def build_parser(prog: str = "tnapf-sim sweep") -> argparse.ArgumentParser:
    ap = parser(prog, DESCRIPTION)
    # Two forms, so --out cannot be required by argparse (--report needs none); the usage shows
    # it as the required part of a run that it is.
    ap.usage = (
        "%(prog)s [-h] [--workers N] [--scheduler ADDRESS] [--retries K] SPEC --out DIR\n"
        f"{' ' * len('usage: ')}%(prog)s --report DIR"
    )
    ap.add_argument("spec", type=Path, nargs="?", metavar="SPEC", help="the study's spec (YAML)")
    ap.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="the study's folder, required with a SPEC (resumed when it holds the same spec)",
    )
    add_cluster_options(ap)
    ap.add_argument(
        "--report", type=Path, metavar="DIR", help="print the summary of a study's folder and stop"
    )
    return ap


def add_cluster_options(ap: argparse.ArgumentParser) -> None:
    """--workers, --scheduler and --retries: where a study's jobs run (sweep and campaign alike)."""
    ap.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        metavar="N",
        help="worker processes of the embedded cluster",
    )
    ap.add_argument(
        "--scheduler", metavar="ADDRESS", help="a Dask scheduler's address, e.g. tcp://10.0.0.5:8786"
    )
    ap.add_argument(
        "--retries", type=int, default=2, metavar="K", help="resubmissions of a job whose worker died"
    )


def open_study(args, load):
    """The study's spec (``load()``) and its open result store in ``args.out``, after the checks
    of the cluster options and the folder. Raises TnapfError or ValueError with one line."""
    if args.workers < 1:
        raise TnapfError(f"--workers must be at least 1, got {args.workers}")
    if args.retries < 0:
        raise TnapfError(f"--retries must be at least 0, got {args.retries}")
    if args.out.exists() and not args.out.is_dir():
        raise TnapfError(f"--out {args.out}: exists and is not a folder")
    from tnapf_sim.sweep.store import ResultStore

    spec = load()
    store = ResultStore(args.out, spec.experiment, spec.data)
    store.open()
    return spec, store


def report_failures(name: str, records) -> None:
    for record in records.values():
        if record["status"] != "done":
            print(f"{name}: job {record['key']} failed: {record['error']}", file=sys.stderr)


def main(argv: list[str] | None = None, prog: str = "tnapf-sim sweep") -> int:
    args = build_parser(prog).parse_args(argv)
    return guarded("sweep", lambda: _main(args))


def sweep_spec_data(data: dict, name: str, out: Path, workers: int) -> int:
    """``tnapf-sim sweep`` of a spec given as data (a study's spec narrowed by a script), written
    as ``name`` in a temporary folder: the sweep keeps it whole in ``out/spec.yaml``."""
    import tempfile

    import yaml

    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / name
        spec.write_text(yaml.safe_dump(data, sort_keys=False))
        return main([str(spec), "--out", str(out), "--workers", str(workers)])


class _JobProgress:
    """Jobs done of the total with rate and time left: a bar in a terminal, else a plain line at
    most every 10 s (and at the end)."""

    def __init__(self, total: int, name: str = "sweep") -> None:
        self.total = total
        self.name = name
        self.seen = 0
        self.t0 = time.monotonic()
        self.last = self.t0
        self.plain = not interactive()
        self.bar = Progress(name, unit="job", bar=not self.plain)
        if not self.plain:
            self.bar.stage("jobs", total=total)

    def __call__(self, record, outcome) -> None:
        self.seen += 1
        self.bar.advance(1)
        now = time.monotonic()
        if self.plain and (self.seen == 1 or now - self.last >= 10.0 or self.seen == self.total):
            self.last = now
            ran = outcome.done + outcome.failed
            rate = ran / (now - self.t0) if now > self.t0 else 0.0
            left = (self.total - self.seen) / rate if rate > 0 else 0.0
            text = (
                f"{self.seen}/{self.total} jobs ({outcome.failed} failed, {outcome.skipped} skipped), "
                f"{rate:.2f} jobs/s"
            )
            if rate > 0 and self.seen < self.total:
                text += f", about {left:.0f} s left"
            say(self.name, text)

    def close(self) -> None:
        self.bar.close()


def _report(folder: Path) -> int:
    from tnapf_sim.sweep.jobs import format_summary_table

    path = folder / "summary.json"
    try:
        summary = json.loads(path.read_text())
        kind, jobs, groups = summary["experiment"], summary["jobs"], summary["groups"]
    except FileNotFoundError:
        raise TnapfError(f"--report {folder}: no summary.json (is it a sweep's --out folder?)") from None
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise TnapfError(f"{path}: not a sweep summary ({exc})") from None
    print(format_summary_table(kind, groups))
    print(
        f"{plural(jobs['total'], 'job')}: {jobs['done']} done, {jobs['failed']} failed, "
        f"{jobs['skipped']} skipped "
        f"(done by an earlier invocation), {jobs['retried']} resubmitted after a worker died"
    )
    return 1 if jobs["failed"] else 0


def _write_results(spec, store, outcome) -> dict:
    """The store's table and summary of every job finished, from ``outcome`` or, without one (an
    interrupted or failed runner), from the records on disk."""
    if outcome is None:
        records = {j.key: r for j in spec.jobs if (r := store.finished(j.key)) is not None}
        counts = {"done": len(records), "failed": 0, "skipped": 0, "retried": 0}
    else:
        records, counts = outcome.records, outcome.counts()
    return store.finish(spec.jobs, records, counts)


def execute(spec, store, args, name: str):
    """Run a spec's jobs into an open store (``args``: workers, scheduler, retries, out). Returns
    the summary and the runner's outcome, or an exit status (interrupted, cluster unreachable)."""
    from tnapf_sim.sweep.runner import run_jobs

    workers = args.workers if args.scheduler else worker_count(name, args.workers, len(spec.jobs))
    where = args.scheduler or f"an embedded cluster of {workers} worker(s)"
    say(name, f"{plural(len(spec.jobs), 'job')} of {spec.source} on {where}; results in {args.out}")
    progress = _JobProgress(len(spec.jobs), name)
    try:
        outcome = run_jobs(
            spec.jobs,
            workers=workers,
            scheduler=args.scheduler,
            inline=False,
            retries=args.retries,
            store=store,
            on_record=progress,
        )
    except TnapfError as exc:  # the cluster cannot be reached: no job ran
        progress.close()
        # a failed start leaves no study behind (an empty table would read as a finished one),
        # and a resumed study's files as they were
        if not store.abandon():
            _write_results(spec, store, None)
        if isinstance(exc, SchedulerError):  # the library says which scheduler; the flag is ours
            exc = f"--scheduler {exc.address}: cannot connect ({exc.reason})"
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except BaseException as exc:
        progress.close()
        # also when interrupted: the table and summary then hold every job finished so far
        summary = _write_results(spec, store, None)
        if not caused_by_ctrl_c(exc):
            raise
        print(
            f"{name}: interrupted; the {summary['jobs']['done']} finished job(s) are kept in {args.out} "
            "(run the same command again to resume)",
            file=sys.stderr,
        )
        return INTERRUPTED
    progress.close()
    summary = _write_results(spec, store, outcome)
    if outcome.skipped:
        say(name, f"skipped {outcome.skipped} job(s) finished by an earlier run into {args.out}")
    return summary, outcome


def _main(args) -> int:
    try:
        if args.report is not None:
            if args.spec is not None:
                raise TnapfError("--report DIR prints a finished study; give no spec with it")
            return _report(args.report)
        if args.spec is None or args.out is None:
            raise TnapfError("a SPEC and --out DIR are required (or --report DIR)")
        from tnapf_sim.experiments.spec import load_spec

        spec, store = open_study(args, lambda: load_spec(args.spec))
    except (TnapfError, ValueError) as exc:
        print(f"sweep: error: {exc}", file=sys.stderr)
        return 2
    finished = execute(spec, store, args, "sweep")
    if isinstance(finished, int):
        return finished
    summary, outcome = finished
    from tnapf_sim.sweep.jobs import format_summary_table

    print(format_summary_table(spec.experiment, summary["groups"]))
    jobs = summary["jobs"]
    print(
        f"{plural(jobs['total'], 'job')}: {jobs['done']} done, {jobs['failed']} failed, "
        f"{jobs['skipped']} skipped "
        f"(done by an earlier invocation), {jobs['retried']} resubmitted after a worker died; "
        f"wrote {args.out}/results.parquet, summary.json"
    )
    report_failures("sweep", outcome.records)
    return 1 if jobs["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())

"""Running many jobs: in this process, on an embedded Dask ``LocalCluster``, or on a Dask cluster
by address. Every way of running many jobs in the project (``sweep``, ``run --seeds``,
``table1 --workers``) comes through :func:`run_jobs`.

What the engine guarantees, and how:

- A job's result depends on the job alone (its parameters hold every seed), so it is the same on
  any worker and with any number of them.
- A job that raises is a *failed* record with its error text; the others go on.
- A job whose worker dies is submitted again, up to ``retries`` times; after that it is a failed
  record saying so. On the embedded cluster the scheduler's own retry allowance is set to 0 so
  that every death is counted here (a cluster started by ``dask scheduler`` keeps its own
  ``distributed.scheduler.allowed-failures``, 3 by default, on top).
- With a :class:`~tnapf_sim.sweep.store.ResultStore`, each record is written the moment it
  arrives and jobs finished earlier are skipped, so an interrupted study loses at most the jobs in
  flight.
- Jobs are drawn from their iterable as they are needed, a few per worker ahead: a study of a
  billion maps starts at once and holds the records of the jobs it has run, not a billion jobs.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from tnapf_sim.errors import JobFailedError, SchedulerError, caused_by_ctrl_c
from tnapf_sim.sweep.jobs import Job, JobKind, job_kind, run_job
from tnapf_sim.sweep.store import ResultStore


@dataclass
class SweepOutcome:
    """The records of every job (by key, in job order) and what became of the jobs.

    ``skipped`` jobs were finished by an earlier invocation into the same store; ``retried``
    counts resubmissions after a worker died.
    """

    records: dict[str, dict[str, Any]] = field(default_factory=dict)
    done: int = 0
    failed: int = 0
    skipped: int = 0
    retried: int = 0

    def counts(self) -> dict[str, int]:
        return {"done": self.done, "failed": self.failed, "skipped": self.skipped, "retried": self.retried}

    def results(self, jobs: Sequence[Job] | None = None) -> list[dict[str, Any]]:
        """The results of ``jobs`` (by default every job run, in job order).

        Raises:
            JobFailedError: a job failed (its key and error text).
        """
        out = []
        for key in self.records if jobs is None else (job.key for job in jobs):
            record = self.records[key]
            if record["status"] != "done":
                raise JobFailedError(f"job {key} failed: {record['error']}")
            out.append(record["result"])
        return out


def execute(job: Job, raise_errors: bool = False, kind: JobKind | None = None) -> dict[str, Any]:
    """Run one job and return its record; an exception becomes a failed record with its text
    (or, with ``raise_errors``, goes on up). ``kind`` is the job's kind, sent along to a worker
    (whose registry may not hold it yet); by default the registry's."""
    t0 = time.perf_counter()
    record: dict[str, Any] = {"key": job.key, "kind": job.kind, "params": job.params}
    try:
        result = run_job(job, kind)
    except Exception as exc:
        if raise_errors or caused_by_ctrl_c(exc):
            raise
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}", result=None)
    else:
        record.update(status="done", error=None, result=result)
    record["job_seconds"] = time.perf_counter() - t0
    return record


def execute_on_worker(job: Job, kind: JobKind | None = None) -> dict[str, Any]:
    """:func:`execute` on a Dask worker: one compiled thread and one ray-cast thread per worker
    process, as the worker has one task thread and its siblings have the other cores (numba's
    parallel loops and PyBullet's ray batches give the same results on any thread count)."""
    import numba

    from tnapf_sim.sim.lidar import share_the_cores

    numba.set_num_threads(1)
    share_the_cores(1)
    return execute(job, kind=kind)


def _ignore_ctrl_c() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ctrl_c_ignored():
    """A worker plugin: Dask runs its ``setup`` on every worker, also on one restarted after a death."""
    from distributed import WorkerPlugin

    class CtrlCIgnored(WorkerPlugin):
        def setup(self, worker) -> None:
            _ignore_ctrl_c()

    return CtrlCIgnored()


def local_cluster(workers: int):
    """An embedded LocalCluster: ``workers`` processes of one thread, no dashboard, and no retry
    allowance of its own (deaths are counted by :func:`run_jobs`)."""
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: no clash with another cluster
            silence_logs=logging.ERROR,
        )


#: Jobs submitted to a cluster ahead of the results, per worker: enough to keep every worker busy
#: while results come back, few enough that the jobs not yet run are never all in memory.
AHEAD_PER_WORKER = 4


def run_jobs(
    jobs: Iterable[Job],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    client: Any = None,
    inline: bool | None = None,
    retries: int = 2,
    store: ResultStore | None = None,
    on_record: Callable[[dict[str, Any], SweepOutcome], None] | None = None,
    raise_errors: bool = False,
) -> SweepOutcome:
    """Run every job once and return their records.

    Args:
        jobs: the jobs, drawn as they are needed (a generator is never expanded whole); a job
            whose key came before is run once.
        workers: worker processes of the embedded cluster.
        scheduler: a Dask scheduler's address (``tcp://host:8786``) to run on instead.
        client: a ``dask.distributed.Client`` to run on (tests, notebooks); it is not closed.
        inline: run in this process, one job after another. By default jobs run inline when one
            worker and no scheduler or client is asked for.
        retries: how many times a job whose worker died is submitted again.
        store: where records are written as they arrive and earlier ones are found.
        on_record: called with each record as it arrives (finished, failed or skipped).
        raise_errors: inline, let a job's exception end the call (a command that runs a few
            jobs of its own reports the error as it is); on a cluster failures stay records.
    """
    if retries < 0:
        raise ValueError(f"retries must be >= 0, got {retries}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    outcome = SweepOutcome()
    order: list[str] = []

    def pending() -> Iterator[Job]:
        seen: set[str] = set()
        for job in jobs:
            if job.key in seen:
                continue
            seen.add(job.key)
            order.append(job.key)
            earlier = store.finished(job.key) if store is not None else None
            if earlier is None:
                yield job
                continue
            outcome.records[job.key] = earlier
            outcome.skipped += 1
            if on_record is not None:
                on_record(earlier, outcome)

    def arrive(record: dict[str, Any]) -> None:
        outcome.records[record["key"]] = record
        if record["status"] == "done":
            outcome.done += 1
        else:
            outcome.failed += 1
        if store is not None:
            store.put(record)
        if on_record is not None:
            on_record(record, outcome)

    if inline is None:
        inline = workers == 1 and scheduler is None and client is None
    if inline:
        for job in pending():
            arrive(execute(job, raise_errors=raise_errors))
    else:
        _run_on_dask(pending(), workers, scheduler, client, retries, arrive, outcome)
    outcome.records = {key: outcome.records[key] for key in order if key in outcome.records}
    return outcome


def _connect(workers: int, scheduler: str | None):
    """A client of the cluster at ``scheduler``, or of a new embedded one; and that cluster."""
    from dask.distributed import Client

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc)
        # the client that failed half-way is finalised here, now that the traceback no longer
        # holds it: left to the garbage collector, its __del__ may run inside the next client's
        # start and wait there for that client's own loop lock (a hang seen in the test suite)
        import gc

        gc.collect()
        raise SchedulerError(scheduler, reason)
    cluster = local_cluster(workers)
    client = Client(cluster)
    # Ctrl-C in a terminal reaches the whole process group: the embedded workers leave the
    # shutdown to this process instead of each printing a traceback
    client.register_plugin(_ctrl_c_ignored(), name="tnapf-sim-ctrl-c")
    return client, cluster


def _run_on_dask(pending, workers, scheduler, client, retries, arrive, outcome) -> None:
    from dask.distributed import as_completed
    from distributed.scheduler import KilledWorker

    first = next(pending, None)
    if first is None:  # nothing left to run: no cluster is started
        return
    cluster = None
    own_client = client is None
    if own_client:
        client, cluster = _connect(workers, scheduler)
    try:
        futures = {}
        flow = as_completed()

        def submit(job: Job, attempt: int) -> None:
            # the kind object travels with the job: unpickling it imports the module that
            # defines it on the worker, whatever that worker has imported so far
            future = client.submit(
                execute_on_worker,
                job,
                job_kind(job.kind),
                key=f"{job.key}-{attempt}",
                pure=False,
            )
            futures[future] = (job, attempt)
            flow.add(future)

        ahead = AHEAD_PER_WORKER * max(1, workers if own_client and scheduler is None else _cores(client))
        submit(first, 0)
        for job in pending:
            submit(job, 0)
            if len(futures) >= ahead:
                break
        for future in flow:
            job, attempt = futures.pop(future)
            if future.status == "finished":
                arrive(future.result())
            else:
                exc = future.exception()
                if isinstance(exc, KilledWorker) and attempt < retries:
                    outcome.retried += 1
                    submit(job, attempt + 1)
                else:
                    why = (
                        f"its worker died {attempt + 1} time(s) ({exc})"
                        if isinstance(exc, KilledWorker)
                        else f"{type(exc).__name__}: {exc}"
                    )
                    arrive({"key": job.key, "kind": job.kind, "params": job.params, "status": "failed",
                            "error": why, "result": None, "job_seconds": None})  # fmt: skip
            future.release()
            for job in pending:  # one in, one out: keep the same number in flight
                submit(job, 0)
                break
    finally:
        if own_client:
            client.close()
            if cluster is not None:
                cluster.close()


def _cores(client) -> int:
    """The task threads of the cluster behind ``client`` (at least one)."""
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # a cluster that cannot say: keep a few jobs ahead all the same
        return 1

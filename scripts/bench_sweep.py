"""What the sweep engine costs and gains: a corridor study run in a plain loop, then on the embedded
Dask cluster with 1 and with 2 workers.

Prints the speed-up of 2 workers over 1 (floor: 1.6x on a 2-core machine), the engine's overhead
per job against the plain loop (floor: under 5 % for jobs of 5 s or more), and each worker's peak
memory (floor: under 1 GiB).

    python scripts/bench_sweep.py            # 40 jobs: about 7 minutes on 2 cores
    python scripts/bench_sweep.py --jobs 8   # a quick look
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

from tnapf_sim.experiments.campaign import Job, navigation_params
from tnapf_sim.experiments.table3 import DEFAULT_PLANNERS
from tnapf_sim.sweep.runner import execute, local_cluster, run_jobs


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def corridor_jobs(count: int) -> list[Job]:
    """``count`` corridor runs (seeds 0..count-1) with the default planners and configuration."""
    return [
        Job("navigation", navigation_params("corridor", s, DEFAULT_PLANNERS, {}, {})) for s in range(count)
    ]


def on_cluster(jobs: list[Job], workers: int) -> tuple[float, float, list[float], object]:
    from dask.distributed import Client

    cluster = local_cluster(workers)
    try:
        with Client(cluster) as client:
            client.wait_for_workers(workers)
            # every worker loads the compiled kernels once (from the disk cache), as the plain loop
            # did before its clock started; a long study pays this once per worker
            t0 = time.perf_counter()
            client.run(execute, jobs[0])
            warm = time.perf_counter() - t0
            t0 = time.perf_counter()
            outcome = run_jobs(jobs, client=client)
            wall = time.perf_counter() - t0
            peaks = list(client.run(_peak_rss_mib).values())
    finally:
        cluster.close()
    return wall, warm, peaks, outcome


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=40)
    args = ap.parse_args()
    jobs = corridor_jobs(args.jobs)
    # a worker runs one compiled thread (see sweep.runner); so does the loop it is compared with
    import numba

    numba.set_num_threads(1)
    run_jobs(jobs[:1])  # compile (or load) the kernels once, so no contender pays for it

    t0 = time.perf_counter()
    plain = run_jobs(jobs)  # inline: a plain loop in this process
    plain_wall = time.perf_counter() - t0
    job_times = [r["job_seconds"] for r in plain.records.values()]
    one_wall, one_warm, one_peaks, one = on_cluster(jobs, 1)
    two_wall, two_warm, two_peaks, two = on_cluster(jobs, 2)
    for outcome in (plain, one, two):
        assert outcome.done == len(jobs), outcome.counts()

    n = len(jobs)
    mean_job = statistics.mean(job_times)
    overhead = (one_wall - plain_wall) / n
    in_worker = [r["job_seconds"] for r in one.records.values()]
    engine = (one_wall - sum(in_worker)) / n  # scheduling, transfer and the record's write
    print(f"{n} corridor jobs, median job {statistics.median(job_times):.2f} s in the plain loop")
    print(f"plain loop          {plain_wall:8.1f} s")
    print(f"Dask, 1 worker      {one_wall:8.1f} s   overhead {overhead:+.3f} s/job "
          f"({100 * overhead / mean_job:+.1f} % of a job; floor < 5 %)")  # fmt: skip
    print(
        f"   of which outside the jobs {engine:+.3f} s/job ({100 * engine / mean_job:+.1f} %); the jobs "
        f"themselves {statistics.mean(in_worker):.2f} s in the worker against {mean_job:.2f} s in the loop"
    )
    print(f"   worker warm-up (kernels from the disk cache, once per worker) {one_warm:.1f} s, not counted")
    speed_up = one_wall / two_wall
    print(f"Dask, 2 workers     {two_wall:8.1f} s   speed-up over 1 worker {speed_up:.2f}x (floor 1.6x)")
    print(f"worker peak memory  {max(one_peaks + two_peaks):8.0f} MiB (floor < 1024 MiB)")


if __name__ == "__main__":
    main()

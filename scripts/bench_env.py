"""Env steps per second of ``tnapf_sim/Nav-v0``: one env, and N envs in gymnasium's sync and async
vector envs, on a shipped world, a generated one and fresh generated worlds.

    python scripts/bench_env.py [--envs N] [--steps 400] [--worlds corridor,barn:3,barn:3+fresh]

Each env step is one 50 ms control period (12 physics steps, a lidar scan every 44). Every case
drives the same fixed twist and ends episodes as the vector envs do (gymnasium's default
autoreset: the step after an episode's end is a reset, and counts as a step), so that the single
env and the vector envs pay for their resets alike. Set-up (the first reset, numba's cache load,
PyBullet's start) is done before the clock starts.

Rows, per world:
  single             one env in this process, its default settings (rays on every core)
  single, 1 ray thr  one env with ``ray_threads=1``: what each vector env worker runs
  sync N             N envs stepped one after the other in this process
  async N            gymnasium's AsyncVectorEnv, one worker process per env (default settings:
                     one ray thread per worker)
  async N, all thr   the same with ``ray_threads=0`` in every worker (the old behaviour)
  N apart            N single envs (one ray thread) in N processes of their own at once, with
                     nothing between them: the most N processes get out of this machine, the
                     ceiling any vector env of N works under

Rates are total env steps per second over the N envs. ``x single`` is the rate over the single
env's; the floor asks async N >= 0.8 x N x single on N idle cores. ``cpu ms/step`` is processor
time per env step over every process and thread involved (workers and this one); it moves much
less with the machine's load than the rates do (15-30 % between runs on a busy machine, against
2x for the rates), and what a vector env spends per step over the single env is what its round
trips and contention cost. The load average before the run says whether the machine was idle:
wall-clock rates taken while other work runs are noise.

Under each world's table, ``where async N's time goes`` splits the async row's wall time, from a
clock around every env call in the workers and around every vector step in this process:

  env work       the mean env's time in its step (or reset) per vector step
  imbalance      the slowest env's time over the mean's: the others wait for it in lockstep (a
                 scan step against a plain one, a reset against a step)
  round trips    the vector step's time over the slowest env's: sending the actions, waking the
                 workers, their replies, waking this process, and gathering the results

and compares the workers' mean env call with the single env's on one ray thread (what two
processes at once cost each other on the cores, with the round trips' own work in the workers).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numpy as np

import tnapf_sim.envs  # noqa: F401  (registers the env)
from tnapf_sim.envs import ENV_ID

try:  # optional: processor time of the vector envs' worker processes
    import psutil
except ImportError:  # pragma: no cover - the rates are printed without it
    psutil = None

ACTION = np.array([0.2, 0.1], np.float32)
FLOOR = 0.8  # async N envs must reach FLOOR x N x the single env's rate


def _cpu_self() -> float:
    t = os.times()
    return t.user + t.system


def _cpu_children(venv) -> float | None:
    """Processor seconds of the async vector env's live worker processes (None if unknown)."""
    if psutil is None:
        return None
    total = 0.0
    for proc in getattr(venv.unwrapped, "processes", []):
        try:
            c = psutil.Process(proc.pid).cpu_times()
        except psutil.Error:
            return None
        total += c.user + c.system
    return total


class _CallClock(gym.Wrapper):
    """Keeps the start and end of each of the env's steps and resets in ``calls`` (for the
    lockstep's split; ``venv.call("calls")`` fetches them from the workers)."""

    def __init__(self, env):
        super().__init__(env)
        self.calls: list[tuple[float, float]] = []

    def _clocked(self, call, *args, **kwargs):
        t0 = time.perf_counter()
        out = call(*args, **kwargs)
        self.calls.append((t0, time.perf_counter()))
        return out

    def step(self, action):
        return self._clocked(self.env.step, action)

    def reset(self, **kwargs):
        return self._clocked(self.env.reset, **kwargs)


def lockstep_split(vector_s, env_calls) -> dict[str, float]:
    """Seconds of env work, imbalance and round trips over the timed vector steps.

    ``vector_s``: each vector step's wall time in this process; ``env_calls``: per env, the
    (start, end) of its call in each of those steps. Every vector step makes one call per env
    (a step, or the reset the autoreset makes instead), so the k-th calls belong together."""
    dur = np.array([[t1 - t0 for t0, t1 in calls] for calls in env_calls])  # (envs, steps)
    slowest, mean = dur.max(axis=0), dur.mean(axis=0)
    return {
        "env work": float(mean.sum()),
        "imbalance": float((slowest - mean).sum()),
        "round trips": float(np.sum(np.asarray(vector_s) - slowest)),
        "mean env call": float(dur.mean()),
    }


def _env_kwargs(world: str) -> dict:
    name, _, mode = world.partition("+")
    return {"world": name, "fresh_worlds": mode == "fresh"}


def _timed_steps(env, steps: int) -> tuple[float, float, float, int]:
    """(clock at the start, clock at the end, processor seconds, resets) of ``steps`` env steps,
    ending episodes as gymnasium's vector envs do: the step after an end is a reset."""
    done, resets = False, 0
    c0, t0 = _cpu_self(), time.perf_counter()
    for _ in range(steps):
        if done:
            env.reset()
            resets += 1
            done = False
        else:
            _, _, term, trunc, _ = env.step(ACTION)
            done = term or trunc
    return t0, time.perf_counter(), _cpu_self() - c0, resets


def _ready_env(world: str, ray_threads: int | None):
    env = gym.make(ENV_ID, ray_threads=ray_threads, **_env_kwargs(world))
    env.reset(seed=0)
    for _ in range(20):
        env.step(ACTION)
    return env


def bench_single(world: str, steps: int, ray_threads: int | None) -> tuple[float, float, int]:
    """(steps/s, cpu ms per step, resets) of one env in this process."""
    env = _ready_env(world, ray_threads)
    t0, t1, cpu, resets = _timed_steps(env, steps)
    env.close()
    return steps / (t1 - t0), 1e3 * cpu / steps, resets


def _apart_worker(world: str, steps: int, start, out) -> None:
    env = _ready_env(world, 1)
    start.wait(timeout=300)  # every process starts its clock at once
    out.put(_timed_steps(env, steps))
    env.close()


def bench_apart(world: str, steps: int, n: int) -> tuple[float, float, int]:
    """(env steps/s, cpu ms per env step, resets) of N single envs, each in a process of its own,
    stepped at the same time and exchanging nothing: all their steps over the span from the
    first start to the last end (perf_counter is one clock for every process here)."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    start, out = ctx.Barrier(n), ctx.Queue()
    procs = [
        ctx.Process(target=_apart_worker, args=(world, steps, start, out), daemon=True) for _ in range(n)
    ]
    try:
        for proc in procs:
            proc.start()
        rows = [out.get(timeout=900) for _ in procs]  # a worker that died leaves the rest at the barrier
    finally:
        for proc in procs:
            proc.join(timeout=30)
            if proc.is_alive():
                proc.terminate()
    span = max(r[1] for r in rows) - min(r[0] for r in rows)
    return n * steps / span, 1e3 * sum(r[2] for r in rows) / (n * steps), sum(r[3] for r in rows)


def bench_vector(world: str, steps: int, n: int, mode: str, ray_threads: int | None):
    """(env steps/s, cpu ms per env step or None, resets, lockstep split or None) of N envs in a
    vector env; the split (``lockstep_split``) is measured for the async one."""
    kwargs = {"ray_threads": ray_threads, **_env_kwargs(world)}
    clocked = mode == "async"
    wrappers = [_CallClock] if clocked else None
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode=mode, wrappers=wrappers, **kwargs)
    venv.reset(seed=0)
    actions = np.tile(ACTION, (n, 1))
    for _ in range(20):
        venv.step(actions)
    before = [len(c) for c in venv.call("calls")] if clocked else None
    rounds = max(1, steps // n)
    resets = 0
    vector_s = np.empty(rounds)
    k0, c0, t0 = _cpu_children(venv), _cpu_self(), time.perf_counter()
    for k in range(rounds):
        ts = time.perf_counter()
        _, _, term, trunc, _ = venv.step(actions)
        vector_s[k] = time.perf_counter() - ts
        resets += int(np.count_nonzero(term | trunc))
    wall, cpu = time.perf_counter() - t0, _cpu_self() - c0
    k1 = _cpu_children(venv)
    split = None
    if clocked:
        calls = [c[b : b + rounds] for c, b in zip(venv.call("calls"), before, strict=True)]
        split = lockstep_split(vector_s, calls)
    venv.close()
    if mode == "async":
        cpu = None if k0 is None or k1 is None else cpu + (k1 - k0)
    return n * rounds / wall, None if cpu is None else 1e3 * cpu / (n * rounds), resets, split


def _print_split(n: int, split: dict[str, float], one_rate: float) -> None:
    parts = ("env work", "imbalance", "round trips")
    total = sum(split[p] for p in parts)
    shares = ", ".join(f"{p} {100 * split[p] / total:.0f} %" for p in parts)
    print(f"where async {n}'s time goes (the best repeat's verdict row): {shares}")
    slower = split["mean env call"] * one_rate  # a worker's env call over the single env's step
    print(
        f"  the workers' mean env call: {1e3 * split['mean env call']:.2f} ms, {slower:.2f}x the single"
        f" env's {1e3 / one_rate:.2f} ms on one ray thread; with no imbalance and no round trips,"
        f" async {n} would make {n / slower:.2f}x that single env"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    ap.add_argument("--envs", type=int, default=cores, help="N, envs per vector env (default: the cores)")
    ap.add_argument("--steps", type=int, default=400, help="env steps timed per row (default 400)")
    ap.add_argument(
        "--worlds",
        default="corridor,barn:3,barn:3+fresh",
        help="comma-separated worlds; NAME+fresh draws a new world of that family at every reset",
    )
    ap.add_argument("--quick", action="store_true", help="only single, single 1 ray thread, async N, N apart")
    ap.add_argument(
        "--repeat", type=int, default=1, help="time every row this many times and keep its best (default 1)"
    )
    args = ap.parse_args(argv)
    if args.envs < 1 or args.steps < 1 or args.repeat < 1:
        ap.error("--envs, --steps and --repeat must be at least 1")
    n = args.envs
    load1, load5, _ = os.getloadavg()
    idle = load1 < 0.5
    print(f"cores available: {cores}; envs per vector env N = {n}; best of {args.repeat} per row")
    print(
        f"load average before the run: {load1:.2f} (1 min), {load5:.2f} (5 min): "
        + ("idle" if idle else "NOT idle: wall-clock rates are skewed by other work; compare cpu ms/step")
    )
    print(f"floor: async N >= {FLOOR} x N = {FLOOR * n:.2f}x the single env\n")
    header = (
        f"{'world':<14} {'case':<22} {'env steps/s':>11} {'x single':>9} {'cpu ms/step':>11} {'resets':>6}"
    )
    cases = [("single", None, None), ("single, 1 ray thr", None, 1)]
    if not args.quick:
        cases.append((f"sync {n}", "sync", None))
    cases.append((f"async {n}", "async", None))
    if not args.quick:
        cases.append((f"async {n}, all thr", "async", 0))
    cases.append((f"{n} apart", "apart", None))
    summary = []
    for world in [w.strip() for w in args.worlds.split(",") if w.strip()]:
        best: dict[str, tuple] = {}
        within: list[tuple[float, float, float]] = []  # each repeat's ratios, from rows of that repeat
        for _ in range(args.repeat):  # rows interleaved, so that a burst of other work hits them alike
            rows: dict[str, tuple] = {}
            for label, mode, threads in cases:
                if mode is None:
                    row = bench_single(world, args.steps, threads)
                elif mode == "apart":
                    row = bench_apart(world, args.steps, n)
                else:
                    row = bench_vector(world, args.steps, n, mode, threads)
                rows[label] = row
                if label not in best or row[0] > best[label][0]:
                    best[label] = row
            one = rows["single, 1 ray thr"][0]
            within.append(
                (
                    rows[f"async {n}"][0] / rows["single"][0],
                    rows[f"async {n}"][0] / one,
                    rows[f"{n} apart"][0] / one,
                    rows[f"async {n}"][3],
                    one,
                )
            )
        print(header)
        single = best["single"][0]
        for label, _, _ in cases:
            rate, cpu, resets = best[label][:3]
            cpu_text = "-" if cpu is None else f"{cpu:.2f}"
            ratio = rate / single
            print(f"{world:<14} {label:<22} {rate:>11.0f} {ratio:>9.2f} {cpu_text:>11} {resets:>6}")
        # the verdicts from ratios within one repeat (the best one), never across repeats: the
        # machine's speed may move between them
        chosen = max(within, key=lambda r: r[0])
        summary.append((world, *chosen[:3]))
        _print_split(n, chosen[3], chosen[4])
        print()
    print(f"async {n} against the floor ({FLOOR} x {n} = {FLOOR * n:.2f}x the single env):")
    for world, ratio, per_core, ceiling in summary:
        verdict = "met" if ratio >= FLOOR * n else "NOT met"
        print(
            f"  {world:<14} {ratio:.2f}x the single env = {ratio / n:.2f} x N x single: {verdict}"
            f"  ({per_core:.2f}x the single env on one ray thread; {n} envs apart, this machine's"
            f" ceiling: {ceiling:.2f}x)"
        )
    if not idle:
        print("(the machine was not idle: take the verdicts again on an idle one)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

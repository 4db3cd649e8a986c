"""Steps per second of ``tnapf_sim/Nav-v0``: one env, and vectorised (sync and async, 2 envs).

    python scripts/bench_env.py [--steps 600]

Each env step is one 50 ms control period (12 physics steps, a lidar scan every 44). The baseline
is the single env; the vectorised figures are total env steps per second across the envs, so
their ratio to the baseline says what vectorisation buys on this machine.
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np

import tnapf_sim.envs  # noqa: F401  (registers the env)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=600)
    args = ap.parse_args(argv)
    action = np.array([0.2, 0.1], np.float32)
    env = gym.make("tnapf_sim/Nav-v0")
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(args.steps):
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
    single = args.steps / (time.perf_counter() - t0)
    env.close()
    print(f"single env: {single:.0f} steps/s ({single * 0.05:.0f}x real time)")
    for mode in ("sync", "async"):
        venv = gym.make_vec("tnapf_sim/Nav-v0", num_envs=2, vectorization_mode=mode)
        venv.reset(seed=0)
        actions = np.tile(action, (2, 1))
        t0 = time.perf_counter()
        for _ in range(args.steps // 2):
            venv.step(actions)
        rate = 2 * (args.steps // 2) / (time.perf_counter() - t0)
        venv.close()
        print(f"{mode} vector env (2 envs): {rate:.0f} env steps/s, {rate / single:.2f}x the single env")
    return 0


if __name__ == "__main__":
    sys.exit(main())

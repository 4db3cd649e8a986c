"""The raw gymnasium loop on ``tnapf_sim/Nav-v0`` with random actions.

python scripts/random_agent.py [--steps 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym

import tnapf_sim.envs  # noqa: F401  (registers the env)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    env = gym.make("tnapf_sim/Nav-v0")
    env.action_space.seed(args.seed)
    obs, info = env.reset(seed=args.seed)
    total = 0.0
    for t in range(args.steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        if terminated or truncated:
            print(
                f"episode ended at step {t + 1}: reached {info['reached_goal']}, "
                f"collisions {info['collisions']}"
            )
            obs, info = env.reset()
    print(f"{args.steps} random steps, total reward {total:.2f}")
    env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

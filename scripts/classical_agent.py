"""Drive ``tnapf_sim/Nav-v0`` with a planner and the pure-pursuit controller: RL's reference score.

python scripts/classical_agent.py [--planner tnapf] [--world corridor] [--episodes 3] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys

import gymnasium as gym

import tnapf_sim.envs  # noqa: F401  (registers the env)
from tnapf_sim.envs.classical import ClassicalPolicy, run_episode
from tnapf_sim.planning import available_planners


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--planner", default="astar")
    ap.add_argument("--world", default="corridor")
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if args.planner not in available_planners():
        ap.error(f"--planner: unknown planner {args.planner!r} (planners: {', '.join(available_planners())})")
    if args.episodes < 1 or args.seed < 0:
        ap.error("--episodes must be at least 1 and --seed at least 0")
    try:
        env = gym.make("tnapf_sim/Nav-v0", world=args.world)
    except ValueError as exc:
        ap.error(f"--world: {exc}")
    policy = ClassicalPolicy(args.planner)
    reached = 0
    for k in range(args.episodes):
        try:
            r = run_episode(env, policy, args.seed + k)
        except RuntimeError as exc:  # the planner found no path: the episode is not driven
            print(f"episode {k} (seed {args.seed + k}): not driven: {exc}")
            continue
        reached += r["reached_goal"]
        print(
            f"episode {k} (seed {args.seed + k}): return {r['return']:.2f}, {r['steps']} steps, "
            f"reached {r['reached_goal']}, collisions {r['collisions']}, "
            f"{r['distance_to_goal']:.3f} m from goal"
        )
    print(f"{args.planner}: reached the goal in {reached}/{args.episodes} episodes")
    env.close()
    return 0 if reached == args.episodes else 1


if __name__ == "__main__":
    sys.exit(main())

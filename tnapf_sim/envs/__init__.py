"""Gymnasium environments: the only package that imports gymnasium."""

import gymnasium

ENV_ID = "tnapf_sim/Nav-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="tnapf_sim.envs.nav_env:NavEnv", max_episode_steps=1200)

__all__ = ["ENV_ID"]

import pickle
import sys
import warnings

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

from tnapf_sim.envs import ENV_ID
from tnapf_sim.envs.classical import ClassicalPolicy, run_episode
from tnapf_sim.sim import lidar

ACTIONS = [np.array([0.3, 0.2 * np.sin(k / 5)], np.float32) for k in range(40)]


def rollout(env, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs["scan"].copy()]
    rewards = []
    for a in ACTIONS:
        obs, r, term, trunc, _ = env.step(a)
        out.append(np.concatenate([obs["scan"], obs["goal"], obs["twist"]]))
        rewards.append(r)
    return out, rewards


def test_registered_on_import_and_passes_the_env_checker():
    assert ENV_ID in gym.registry and gym.registry[ENV_ID].max_episode_steps == 1200
    env = gym.make(ENV_ID, render_mode="rgb_array")
    # The action space is in physical units on purpose (docs/env.md); that is the checker's only remark.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=False)
    assert [str(w.message) for w in caught if "symmetric and normalized" in str(w.message)] == [
        str(w.message) for w in caught
    ] and len(caught) == 1
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (320, 640, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env.close()


def test_same_seed_same_observations_and_rewards():
    a, b = gym.make(ENV_ID), gym.make(ENV_ID)
    (oa, ra), (ob, rb) = rollout(a, 7), rollout(b, 7)
    assert all(np.array_equal(x, y) for x, y in zip(oa, ob, strict=True)) and ra == rb
    oc, _ = rollout(a, 8)
    assert not np.array_equal(oa[0], oc[0])  # another seed: other start jitter and sensor noise
    a.close()
    b.close()


def test_spaces_hold_what_they_say():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert obs["scan"].dtype == np.float32 and env.action_space.dtype == np.float32
    assert np.all(obs["scan"] <= 12.0) and np.all(obs["scan"] >= 0.15)
    assert set(info) >= {"true_pose", "odom_pose", "distance_to_goal", "collisions", "reached_goal"}
    env.close()


def test_reset_options_and_bad_input():
    env = gym.make(ENV_ID)
    obs, info = env.reset(seed=0, options={"start": (1.1, 1.0, 0.0), "goal": (1.1, 3.0)})
    assert np.allclose(info["true_pose"][:2], (1.1, 1.0), atol=0.01)
    assert obs["goal"][0] == pytest.approx(2.0, abs=0.02)
    _, info = env.reset(seed=0, options={"world": "office"})
    assert env.unwrapped.world.name == "office"
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"goals": (1, 1)})
    with pytest.raises(ValueError, match="inside a solid"):
        env.reset(options={"world": "corridor", "goal": (0.55, 3.2)})
    with pytest.raises(ValueError, match="did you mean 'corridor'"):
        gym.make(ENV_ID, world="coridor")
    env.close()


def test_close_releases_the_client_and_a_pickled_env_starts_afresh():
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=1)
    cid = env.sim.cid
    clone = pickle.loads(pickle.dumps(env))
    assert clone.sim is None
    clone.reset(seed=1)
    assert clone.sim.cid != cid
    env.close()
    assert p.getConnectionInfo(physicsClientId=cid)["isConnected"] == 0
    clone.close()


def _flat(obs, i=None):
    pick = (lambda v: v) if i is None else (lambda v: v[i])
    return np.concatenate([pick(obs["scan"]), pick(obs["goal"]), pick(obs["twist"])])


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs_step_as_single_envs_with_the_same_seeds(mode):
    """Env i of a vector env reset with seed s is a single env reset with seed s + i, step for
    step, also across processes (async); a worker process casts its rays on one thread."""
    action = np.array([0.2, 0.0], np.float32)
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode)
    obs, _ = venv.reset(seed=3)
    assert obs["scan"].shape == (2, 360)
    vec = [[_flat(obs, i)] for i in range(2)]
    for _ in range(12):  # four scans
        obs, rewards, term, trunc, _ = venv.step(np.tile(action, (2, 1)))
        assert rewards.shape == (2,) and not (term | trunc).any()
        for i in range(2):
            vec[i].append(_flat(obs, i))
    threads = venv.call("lidar_threads")
    venv.close()
    # sync: this process's "every core" (0 alone, 1 in a test process that shares the cores)
    here = lidar.every_core_threads()
    assert tuple(threads) == ((1, 1) if mode == "async" else (here, here))
    for i in range(2):
        env = gym.make(ENV_ID)
        single = [_flat(env.reset(seed=3 + i)[0])]
        single += [_flat(env.step(action)[0]) for _ in range(12)]
        env.close()
        assert all(np.array_equal(a, b) for a, b in zip(vec[i], single, strict=True)), f"env {i}"
    assert not np.array_equal(vec[0][-1], vec[1][-1])


def test_ray_threads_reach_the_lidar_and_leave_the_observations_alone(monkeypatch):
    asked = []
    cast = p.rayTestBatch

    def recording(*args, **kwargs):
        asked.append(kwargs["numThreads"])
        return cast(*args, **kwargs)

    monkeypatch.setattr(p, "rayTestBatch", recording)
    monkeypatch.setattr(lidar, "_EVERY_CORE", 0)  # a test process shares the cores (conftest)
    runs = {}
    for threads in (None, 1, 2):
        env = gym.make(ENV_ID, ray_threads=threads)
        asked.clear()
        runs[threads], _ = rollout(env, 5)
        # alone in its process the default keeps the lidar's own setting: every core (0)
        assert set(asked) == {0 if threads is None else threads} and len(asked) >= 10
        assert env.unwrapped.sim.config.lidar.threads == asked[0]
        env.close()
    assert all(np.array_equal(a, b) for a, b in zip(runs[None], runs[1], strict=True))
    assert all(np.array_equal(a, b) for a, b in zip(runs[None], runs[2], strict=True))
    # in a process that shares the cores, "every core" is one thread; a count of its own stays
    lidar.share_the_cores(1)
    for threads, expected in ((None, 1), (2, 2)):
        env = gym.make(ENV_ID, ray_threads=threads)
        asked.clear()
        rollout(env, 2)
        assert env.unwrapped.lidar_threads() == expected, threads
        env.close()
        assert set(asked) == {expected}, threads
    with pytest.raises(ValueError, match="ray-cast threads must be a whole number"):
        lidar.share_the_cores(-1)
    for bad in (-1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="ray_threads must be None or a whole number"):
            gym.make(ENV_ID, ray_threads=bad)


@pytest.mark.parametrize("planner", ["astar", "tnapf"])
def test_classical_policy_reaches_the_corridor_goal(planner):
    env = gym.make(ENV_ID)
    result = run_episode(env, ClassicalPolicy(planner), seed=0)
    assert result["reached_goal"] and result["collisions"] == 0
    assert result["steps"] < 1200 and result["return"] > 40
    env.close()


def test_the_module_prefix_registers_the_env_in_a_fresh_interpreter():
    import subprocess
    import sys

    code = (
        "import gymnasium as gym, sys\n"
        "assert 'tnapf_sim/Nav-v0' not in gym.registry\n"
        "env = gym.make('tnapf_sim.envs:tnapf_sim/Nav-v0')\n"
        "print(type(env.unwrapped).__name__)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "NavEnv"


def test_faults_reach_the_episode_and_bad_ones_are_refused():
    clean = gym.make(ENV_ID, world="corridor")
    faulty = gym.make(ENV_ID, world="corridor", faults={"lidar": {"dropout": 0.5}})
    try:
        o1, _ = clean.reset(seed=3)
        o2, _ = faulty.reset(seed=3)
        far = clean.unwrapped.sim_config.lidar.range_max
        # dropped beams are reported as range_max: about half of them now, 1 % without the fault
        assert np.mean(o2["scan"] == far) > np.mean(o1["scan"] == far) + 0.3
    finally:
        clean.close()
        faulty.close()
    with pytest.raises(ValueError, match="faults.events.0..close: corridor has no door 'door_x'"):
        gym.make(ENV_ID, world="corridor", faults={"events": [{"at_s": 1, "close": "door_x"}]})
    with pytest.raises(ValueError, match="faults.lidar.dropot: unknown key"):
        gym.make(ENV_ID, world="corridor", faults={"lidar": {"dropot": 0.5}})


def test_a_refused_reset_leaves_the_env_as_it_was():
    env = gym.make(ENV_ID, world="corridor", faults={"events": [{"at_s": 1, "close": "door_west"}]})
    try:
        env.reset(seed=1)
        with pytest.raises(ValueError, match="office has no door 'door_west'"):
            env.reset(options={"world": "office"})
        assert env.unwrapped.world.name == "corridor"  # and its door is still there to close
        for where in ((100.0, 100.0), (-1.0, 2.0)):
            with pytest.raises(ValueError, match=r"start \(.*\) is outside the world or inside a solid"):
                env.reset(options={"start": where})
        env.reset(seed=2)
        for _ in range(100):  # past the door's event at 1 s
            env.step(np.zeros(2, np.float32))
            if env.unwrapped.sim.time >= 1.5:
                break
        assert env.unwrapped.sim.time >= 1.5
    finally:
        env.close()


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display is X11's on Linux")


@linux_only
@pytest.mark.parametrize(
    ("wayland", "why"),
    [
        (None, "neither DISPLAY nor WAYLAND_DISPLAY is set"),
        (
            "wayland-0",
            "WAYLAND_DISPLAY is set but DISPLAY is not, and PyBullet's window needs X11 (XWayland)",
        ),
    ],
    ids=["no-display", "wayland-alone"],
)
def test_human_rendering_without_a_display_fails_at_construction(monkeypatch, wayland, why):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if wayland is not None:
        monkeypatch.setenv("WAYLAND_DISPLAY", wayland)
    # gymnasium.make, not only the class: it would otherwise wrap "rgb_array" in its pygame window,
    # which fails only at reset
    with pytest.raises(gym.error.DependencyNotInstalled) as caught:
        gym.make("tnapf_sim.envs:tnapf_sim/Nav-v0", world="corridor", render_mode="human")
    assert str(caught.value) == (
        f"render_mode='human' opens PyBullet's window, which needs a display: {why} "
        "(render_mode='rgb_array' gives the frames without one)"
    )
    # what this process cannot render is not declared, so check_env's round of the modes holds
    env = gym.make(ENV_ID)
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array"]
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


@linux_only
def test_human_rendering_is_decided_by_the_display_at_construction(monkeypatch):
    monkeypatch.setenv("DISPLAY", ":99")  # construction opens no window: the client starts at reset
    env = gym.make(ENV_ID, render_mode="human")
    assert env.unwrapped.render_mode == "human" and env.unwrapped.sim_config.gui
    assert not any(isinstance(w, gym.wrappers.HumanRendering) for w in _wrappers(env))
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array", "human"]
    env.close()


def _wrappers(env):
    while isinstance(env, gym.Wrapper):
        yield env
        env = env.env


SMALL_HALL = "clutter:0?boxes=2&height=2.5&pillars=2&width=3.0"


def test_generated_world_by_name_and_a_fresh_world_per_reset(tmp_path, monkeypatch):
    monkeypatch.setenv("TNAPF_WORLD_CACHE", str(tmp_path))
    env = gym.make(ENV_ID, world=SMALL_HALL)
    env.reset(seed=0)
    assert env.unwrapped.world.name == SMALL_HALL
    env.close()
    fresh = gym.make(ENV_ID, world=SMALL_HALL, fresh_worlds=True)
    names = []
    for seed in (1, 2, 1):
        obs, _ = fresh.reset(seed=seed)
        names.append(fresh.unwrapped.world.name)
        assert fresh.observation_space.contains(obs)
    # a seeded reset draws its world from the env's generator: the same seed, the same world
    assert names[0] == names[2] != names[1] and all(n.startswith("clutter:") for n in names)
    assert names[0].endswith("?boxes=2&height=2.5&pillars=2&width=3.0")
    fresh.step(np.array([0.2, 0.0], np.float32))
    fresh.close()
    with pytest.raises(ValueError, match="fresh_worlds needs a generated world's name"):
        gym.make(ENV_ID, world="corridor", fresh_worlds=True)
    with pytest.raises(ValueError, match="did you mean 'clutter'"):
        gym.make(ENV_ID, world="cluter:0")


def test_a_refused_reset_of_fresh_worlds_draws_nothing():
    """A refused reset leaves the env's generator as it was, so the next reset draws the world a
    twin env draws without the refused call between."""
    names = []
    for refuse in (False, True):
        env = gym.make(ENV_ID, world="rooms:0", fresh_worlds=True)
        try:
            env.reset(seed=4)
            first = env.unwrapped.world.name
            if refuse:
                with pytest.raises(ValueError, match="is outside the world or inside a solid"):
                    env.reset(options={"start": (-50.0, -50.0)})
                assert env.unwrapped.world.name == first  # the world drawn for it was put back
            env.reset()
            names.append((first, env.unwrapped.world.name))
        finally:
            env.close()
    assert names[0] == names[1] and names[0][0] != names[0][1]

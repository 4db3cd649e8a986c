"""``tnapf_sim/Nav-v0``: drive the simulated Kobuki to a goal from its lidar and odometry.

Observation (a ``Dict`` of float32 boxes):
    ``scan``: the 360 lidar ranges (m). Dropped beams and beams with no return within range are
    reported as range_max; returns closer than range_min as range_min, so a policy never reads a
    near obstacle as a far one.
    ``goal``: (distance m, bearing rad) of the goal in the robot frame, from wheel odometry (what
    the robot knows; its odom frame starts at the true start pose).
    ``twist``: the (v, omega) the base is executing.
Action: a twist (v m/s, omega rad/s) within the base's top speeds; the base's acceleration limits
apply underneath, as on the robot.
Reward per 50 ms step: ``progress_gain`` x (metres closer to the goal, from ground truth)
- ``time_cost``; + ``goal_reward`` on arrival; - ``collision_penalty`` on touching a solid.
``terminated``: within ``goal_tolerance`` of the goal (ground truth) or a collision;
``truncated``: by the registered ``max_episode_steps`` (1200 steps, 60 s).

``world`` is a shipped world's name, a world file, a generated world's name (``barn:17``,
``rooms:3?door_width=1.0``; docs/worlds.md) or a WorldSpec. With ``fresh_worlds=True`` and a
generated name, every ``reset`` draws a new world of that family and those parameters, its seed
taken from the env's generator (so ``reset(seed=s)`` gives the same world again): a curriculum of
unseen worlds for training. ``env.world.name`` names the world of the episode.

``faults`` (a ``faults:`` section's data, see docs/faults.md) make the lidar, wheels and odometry
faulty for the whole episode and play their events at their times from each reset (a door
closes, a box appears, the robot is carried away), for robustness studies of a policy.

``ray_threads`` is how many threads the simulator's lidar casts its rays on (PyBullet's
``rayTestBatch``; 0: every core). The default, None, keeps ``sim_config.lidar.threads`` (0, every
core, unless the config says otherwise), except that in a worker process (gymnasium's
``AsyncVectorEnv``, a process pool) "every core" becomes one thread: such an env shares the cores
with its siblings, and the ray threads of several envs fighting over the same cores cost more CPU
than they save. The rays, and so every observation, are the same whatever the count; only the time
changes (docs/env.md).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import DependencyNotInstalled

from tnapf_sim.config_tree import ConfigError, build
from tnapf_sim.errors import TnapfError
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.sim.faults import FaultsConfig, check_faults_world
from tnapf_sim.sim.lidar import every_core_threads
from tnapf_sim.types import Pose2D, Twist2D, wrap_angle
from tnapf_sim.world import WorldSpec, load_world, rasterize, resolve_world
from tnapf_sim.world.generate import WorldName, generate, is_generated, parse_name

_OPTION_KEYS = ("start", "goal", "world")
#: bound of the observed goal distance (m); any world the robot can cross fits well within it
MAX_GOAL_DISTANCE = 100.0


def _pose(value: Any, what: str) -> Pose2D:
    try:
        vals = [float(v) for v in value]
    except (TypeError, ValueError):
        raise ValueError(f"option {what!r} must be (x, y) or (x, y, yaw), got {value!r}") from None
    if len(vals) not in (2, 3) or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"option {what!r} must be (x, y) or (x, y, yaw) finite numbers, got {value!r}")
    return Pose2D(*vals)


def missing_display() -> str | None:
    """Why PyBullet's window ("human" rendering) cannot open in this process, or None if it can.

    On Linux the window is an X11 one (also under Wayland, through XWayland), so DISPLAY it is;
    elsewhere PyBullet opens its own native window.
    """
    if not sys.platform.startswith("linux") or os.environ.get("DISPLAY"):
        return None
    if os.environ.get("WAYLAND_DISPLAY"):
        return "WAYLAND_DISPLAY is set but DISPLAY is not, and PyBullet's window needs X11 (XWayland)"
    return "neither DISPLAY nor WAYLAND_DISPLAY is set"


class NavEnv(gym.Env):
    """See the module docstring for the spaces, the reward and the episode ends."""

    # Every mode the env has. The class declares "human" wherever it is, so that gymnasium.make
    # hands it over instead of wrapping "rgb_array" in its pygame window (which then fails only at
    # reset without pygame or a display); each instance's metadata names only the modes this
    # process can render, so check_env's round of every declared mode holds without a display.
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        world: str | WorldSpec = "corridor",
        render_mode: str | None = None,
        sim_config: SimConfig | None = None,
        start_jitter: float = 0.1,
        yaw_jitter: float = 0.3,
        goal_tolerance: float = 0.25,
        progress_gain: float = 10.0,
        time_cost: float = 0.01,
        goal_reward: float = 10.0,
        collision_penalty: float = 10.0,
        faults: Any = None,
        fresh_worlds: bool = False,
        ray_threads: int | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        headless = missing_display()
        if render_mode == "human" and headless is not None:
            # as gymnasium's own envs do for a missing pygame: at construction, not at reset
            raise DependencyNotInstalled(
                f"render_mode='human' opens PyBullet's window, which needs a display: {headless} "
                "(render_mode='rgb_array' gives the frames without one)"
            )
        modes = [m for m in NavEnv.metadata["render_modes"] if m != "human" or headless is None]
        self.metadata = {**NavEnv.metadata, "render_modes": modes}
        self.render_mode = render_mode
        self.sim_config = sim_config or SimConfig()
        if render_mode == "human":
            self.sim_config = SimConfig(**{**vars(self.sim_config), "gui": True})
        for name, v in (
            ("start_jitter", start_jitter),
            ("yaw_jitter", yaw_jitter),
            ("goal_tolerance", goal_tolerance),
        ):
            if not math.isfinite(v) or v < 0:
                raise ValueError(f"{name} must be a non-negative number, got {v}")
        self.start_jitter, self.yaw_jitter, self.goal_tolerance = start_jitter, yaw_jitter, goal_tolerance
        if ray_threads is not None and (
            isinstance(ray_threads, bool) or not isinstance(ray_threads, int) or ray_threads < 0
        ):
            raise ValueError(
                f"ray_threads must be None or a whole number >= 0 (0: every core), got {ray_threads!r}"
            )
        self.ray_threads = ray_threads
        self.progress_gain, self.time_cost = progress_gain, time_cost
        self.goal_reward, self.collision_penalty = goal_reward, collision_penalty
        self._fresh = self._fresh_family(world) if fresh_worlds else None
        self._set_world(world)
        self.faults = self._checked_faults(faults)
        lidar = self.sim_config.lidar
        limits = self.sim_config.robot.limits
        self.observation_space = spaces.Dict(
            {
                "scan": spaces.Box(lidar.range_min, lidar.range_max, shape=(lidar.beams,), dtype=np.float32),
                "goal": spaces.Box(
                    np.array([0.0, -math.pi], np.float32),
                    np.array([MAX_GOAL_DISTANCE, math.pi], np.float32),
                    dtype=np.float32,
                ),
                "twist": spaces.Box(
                    np.array([-limits.max_linear, -limits.max_angular], np.float32),
                    np.array([limits.max_linear, limits.max_angular], np.float32),
                    dtype=np.float32,
                ),
            }
        )
        self.action_space = spaces.Box(
            np.array([-limits.max_linear, -limits.max_angular], np.float32),
            np.array([limits.max_linear, limits.max_angular], np.float32),
            dtype=np.float32,
        )
        self.sim: Simulation | None = None
        self._renderer = None

    # -- setup ----------------------------------------------------------------------------------

    def _checked_faults(self, faults: Any) -> FaultsConfig:
        """``faults`` (a FaultsConfig, the data of a ``faults:`` section, or None) for this world:
        sensor and wheel faults act all episode, events at their times from each reset. Boxes and
        slip patches placed ``on_path`` are left out (an episode has no planned path)."""
        if faults is None:
            return FaultsConfig()
        try:
            config = faults if isinstance(faults, FaultsConfig) else build(FaultsConfig, faults, "faults")
            check_faults_world(config, self.world, self.sim_config.robot.base_radius)
        except ConfigError as exc:
            raise ValueError(str(exc)) from None
        return config

    @staticmethod
    def _fresh_family(world: Any) -> WorldName:
        """The family and parameters of ``world`` (a generated world's name), for fresh draws."""
        if not isinstance(world, str) or not is_generated(world):
            raise ValueError(f"fresh_worlds needs a generated world's name such as 'barn:0', got {world!r}")
        try:
            return parse_name(world)
        except TnapfError as exc:
            raise ValueError(str(exc)) from None

    def _draw_world(self) -> None:
        """A new world of the fresh family, its seed from the env's generator (see the docstring)."""
        family = self._fresh
        name = WorldName(family.family, int(self.np_random.integers(2**31 - 1)), family.params)
        try:
            self._set_world(generate(name).world)
        except TnapfError as exc:
            raise ValueError(str(exc)) from None
        self.faults = self._checked_faults(self.faults)

    def _set_world(self, world: str | WorldSpec) -> None:
        if isinstance(world, WorldSpec):
            self.world = world
        else:
            try:
                self.world = load_world(resolve_world(world))
            except TnapfError as exc:
                raise ValueError(str(exc)) from None
        self._truth = None
        self._renderer = None

    @property
    def truth(self):
        """The world's ground-truth raster (0.05 m), e.g. for a classical planner's costmap."""
        if self._truth is None:
            self._truth = rasterize(self.world, 0.05)
        return self._truth

    def lidar_threads(self) -> int:
        """The ray-cast threads the next simulation gets (see ``ray_threads`` in the module
        docstring). Decided at each reset, not at construction: a pickled env may be built in one
        process and run in another."""
        if self.ray_threads is not None:
            return self.ray_threads
        threads = self.sim_config.lidar.threads
        if threads == 0 and multiprocessing.parent_process() is not None:
            return 1
        # a process that said it shares the cores (sim.lidar.share_the_cores) casts "every core" so
        return threads or every_core_threads()

    def _run_config(self) -> SimConfig:
        """``sim_config`` with the lidar's thread count of :meth:`lidar_threads`."""
        threads = self.lidar_threads()
        if threads == self.sim_config.lidar.threads:
            return self.sim_config
        return replace(self.sim_config, lidar=replace(self.sim_config.lidar, threads=threads))

    def _free_pose(self, base: Pose2D, jitter: float, yaw_jitter: float) -> Pose2D:
        """``base`` moved by a seeded random jitter where the robot still fits (bounded tries)."""
        radius = self.sim_config.robot.base_radius
        for _ in range(100):
            dx, dy = self.np_random.uniform(-jitter, jitter, size=2) if jitter else (0.0, 0.0)
            dyaw = self.np_random.uniform(-yaw_jitter, yaw_jitter) if yaw_jitter else 0.0
            pose = Pose2D(base.x + dx, base.y + dy, wrap_angle(base.yaw + dyaw))
            if self.world.clearance(pose.x, pose.y) >= radius + 0.02:
                return pose
        return base

    def _episode_poses(self, options: dict) -> tuple[Pose2D, Pose2D]:
        """The next episode's world (``options["world"]``, or the next fresh one) with its faults,
        and its (start, goal), each checked to lie in the world's free space."""
        if "world" in options:
            self._set_world(options["world"])
            self.faults = self._checked_faults(self.faults)  # its doors and poses, in the new world
        elif self._fresh is not None:
            self._draw_world()
        given = {name: _pose(options[name], name) for name in ("start", "goal") if name in options}
        for name, pose in given.items():
            x, y = pose.x, pose.y
            if self.world.clearance(x, y) <= 0.0 or not self.world.bounds.contains(x, y):
                raise ValueError(f"{name} ({x:g}, {y:g}) is outside the world or inside a solid")
        goal = given.get("goal", self.world.goal)
        start = given.get("start") or self._free_pose(self.world.start, self.start_jitter, self.yaw_jitter)
        return start, goal

    # -- gymnasium API --------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(_OPTION_KEYS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; valid: {', '.join(_OPTION_KEYS)}")
        # a reset that is refused leaves the env as it was: its world, faults and episode, and its
        # generator where the seeding left it, so the next reset draws what this one would have
        before = (self.world, self._truth, self._renderer, self.faults)
        draws = self.np_random.bit_generator.state
        try:
            start, goal = self._episode_poses(options)
        except ValueError:
            self.world, self._truth, self._renderer, self.faults = before
            self.np_random.bit_generator.state = draws
            raise
        self.goal = goal
        if self.sim is not None:
            self.sim.close()
        sim_seed = int(self.np_random.integers(2**31 - 1))  # sensor noise, from the env's generator
        try:
            config = self._run_config()
            self.sim = Simulation(self.world, config, seed=sim_seed, start=start, faults=self.faults)
        except TnapfError as exc:
            raise ValueError(str(exc)) from None
        self._scan = self.sim.last_scan.scan
        self._scan_odom = self.sim.last_scan.odom_pose
        self._twist = Twist2D()
        self._distance = self.sim.true_pose().distance_to(goal)
        self._collisions = 0
        self._track: list[tuple[float, float]] = []
        return self._observation(), self._info(False)

    def step(self, action):
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64).reshape(2)
        a = np.clip(a, self.action_space.low, self.action_space.high)
        step = self.sim.step(Twist2D(float(a[0]), float(a[1])))
        if step.scans:
            self._scan = step.scans[-1].scan
            self._scan_odom = step.scans[-1].odom_pose
        self._twist = step.command
        truth = step.true_pose
        self._track.append((truth.x, truth.y))
        distance = truth.distance_to(self.goal)
        reward = self.progress_gain * (self._distance - distance) - self.time_cost
        self._distance = distance
        collided = len(self.sim.collisions) > self._collisions
        self._collisions = len(self.sim.collisions)
        reached = distance <= self.goal_tolerance
        if reached:
            reward += self.goal_reward
        if collided:
            reward -= self.collision_penalty
        return self._observation(), float(reward), bool(reached or collided), False, self._info(reached)

    def _observation(self) -> dict:
        lidar = self.sim_config.lidar
        r = np.array(self._scan.ranges, dtype=np.float64)
        r = np.where(r == -np.inf, lidar.range_min, r)
        r = np.where(np.isfinite(r), r, lidar.range_max)
        odom = self.sim.odom_pose()
        dx, dy = self.goal.x - odom.x, self.goal.y - odom.y
        bearing = wrap_angle(math.atan2(dy, dx) - odom.yaw)
        return {
            "scan": np.clip(r, lidar.range_min, lidar.range_max).astype(np.float32),
            "goal": np.array([min(math.hypot(dx, dy), MAX_GOAL_DISTANCE), bearing], dtype=np.float32),
            "twist": np.clip(
                np.array([self._twist.v, self._twist.omega], dtype=np.float32),
                self.observation_space["twist"].low,
                self.observation_space["twist"].high,
            ),
        }

    def _info(self, reached: bool) -> dict:
        t, o = self.sim.true_pose(), self.sim.odom_pose()
        return {
            "true_pose": np.array([t.x, t.y, t.yaw]),
            "odom_pose": np.array([o.x, o.y, o.yaw]),
            "distance_to_goal": self._distance,
            "collisions": self._collisions,
            "reached_goal": reached,
            "time": self.sim.time,
            # when the current scan was taken and the odometry then, for a localiser
            "scan_time": self._scan.time,
            "scan_odom_pose": np.array([self._scan_odom.x, self._scan_odom.y, self._scan_odom.yaw]),
        }

    def render(self):
        if self.render_mode != "rgb_array" or self.sim is None:
            return None  # "human": the PyBullet window shows the run by itself
        from tnapf_sim.viz.frames import FrameSize, TopDownPanel
        from tnapf_sim.viz.recorder import render_frame

        if self._renderer is None:
            self._renderer = TopDownPanel(
                self.truth, None, FrameSize().panel, robot_radius=self.sim_config.robot.footprint
            )
        text = f"t={self.sim.time:5.1f} s  v={self._twist.v:4.2f} m/s  goal {self._distance:4.2f} m"
        goal_marker = {"goal": np.array([[self.goal.x, self.goal.y], [self.goal.x, self.goal.y]])}
        track = np.array(self._track)
        pose, odom = self.sim.true_pose(), self.sim.odom_pose()
        return render_frame(self.sim.cid, self._renderer, pose, goal_marker, track, odom, self._scan, text)

    def close(self) -> None:
        if self.sim is not None:
            self.sim.close()
            self.sim = None

    # a PyBullet client cannot be pickled: a pickled env carries its settings and needs reset()
    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state["sim"] = None
        state["_renderer"] = None
        return state

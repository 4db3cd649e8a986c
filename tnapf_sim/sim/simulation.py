"""One simulated run: a world, the robot, its lidar and bumper, stepped on an explicit clock."""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass

import numpy as np
import pybullet as p

from tnapf_sim.errors import StartPoseError, TnapfError
from tnapf_sim.localization.odometry import WheelOdometry
from tnapf_sim.sim.builder import build_world, piece_body
from tnapf_sim.sim.config import OdometryConfig, SimConfig
from tnapf_sim.sim.contacts import CollisionEpisode, CollisionMonitor
from tnapf_sim.sim.faults import FaultEvent, FaultsConfig
from tnapf_sim.sim.lidar import Lidar
from tnapf_sim.sim.robot import Robot
from tnapf_sim.types import Pose2D, Scan, Twist2D
from tnapf_sim.world.spec import Box, WorldSpec

#: Physics steps run before time zero so that the robot, dropped 1 mm above the floor, is at rest.
SETTLE_STEPS = 48


def _faulty_odometry(odometry: OdometryConfig, faults: FaultsConfig, separation: float) -> OdometryConfig:
    """The encoders as the faults make them: noisier, and reading each wheel's travel wrong by
    the scale error plus half the yaw drift's difference each way."""
    from dataclasses import replace

    f = faults.odometry
    half = math.radians(f.yaw_drift_deg_per_m) * separation / 2.0
    left, right = odometry.wheel_scale_error
    return replace(
        odometry,
        wheel_noise=odometry.wheel_noise * faults.wheels.encoder_noise_scale,
        wheel_scale_error=(left + f.scale_error - half, right + f.scale_error + half),
    )


@dataclass(frozen=True)
class ScanRecord:
    """A scan with the odometry the robot had when taking it, and the ground truth for judging."""

    scan: Scan
    odom_pose: Pose2D
    true_pose: Pose2D


@dataclass(frozen=True)
class SimStep:
    """What one control period produced.

    Attributes:
        time: simulated time at the end of the period (s).
        command: the twist the base executed (after its limits).
        odom_pose: wheel odometry at the end of the period.
        true_pose: ground truth at the end of the period.
        scans: scans completed during the period (none, one, or more for a fast lidar).
        touching: whether the robot was touching an obstacle at any physics step of the period.
    """

    time: float
    command: Twist2D
    odom_pose: Pose2D
    true_pose: Pose2D
    scans: tuple[ScanRecord, ...]
    touching: bool


class Simulation:
    """A PyBullet client holding one world and one robot.

    Time advances only through :meth:`step`, one control period at a time; physics runs
    ``config.control_steps`` steps per period and the lidar scans every ``config.scan_steps``
    physics steps (the first scan at time zero). Every random draw comes from generators spawned
    from ``seed``, one per sensor, so switching one sensor's noise off does not change another's.

    ``faults`` (see :mod:`tnapf_sim.sim.faults`) make the sensors, wheels and odometry faulty and
    play their events at their times from time zero; their draws come from a generator of their
    own, so a run without faults is the same as before they existed. Slip patches and boxes placed
    ``on_path`` must have been given a centre first (``FaultsConfig.placed``); unplaced ones are
    left out.

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        world: WorldSpec,
        config: SimConfig | None = None,
        seed: int = 0,
        start: Pose2D | None = None,
        faults: FaultsConfig | None = None,
    ) -> None:
        self.world = world
        self.base_world = world
        self.config = config or SimConfig()
        self.seed = seed
        self.faults = faults or FaultsConfig()
        start = start or world.start
        radius = self.config.robot.base_radius
        clearance = world.clearance(start.x, start.y)
        if clearance < radius:
            raise StartPoseError(
                f"{world.source or world.name}: the robot (radius {radius:g} m) does not fit at "
                f"({start.x:g}, {start.y:g}): nearest obstacle {clearance:.3f} m away"
            )
        if self.config.gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # PyBullet aborts the whole process when its window cannot open; refuse first
            raise TnapfError("the PyBullet window needs a display, but DISPLAY is not set")
        # children 0 and 1 are the sensors', 2 is gmapping-lite's (nav.mapping_run), 3 the faults';
        # spawning more leaves the first ones as they were, so a run without faults is unchanged
        lidar_seq, odom_seq, _, fault_seq = np.random.SeedSequence(seed).spawn(4)
        self._fault_rng = np.random.default_rng(fault_seq)
        self.cid = p.connect(p.GUI if self.config.gui else p.DIRECT)
        if self.cid < 0:
            raise TnapfError("cannot start a PyBullet client (is a display available for its window?)")
        try:
            self._setup(start, np.random.default_rng(lidar_seq), np.random.default_rng(odom_seq))
        except BaseException:
            self.close()
            raise

    def _setup(self, start: Pose2D, lidar_rng: np.random.Generator, odom_rng: np.random.Generator) -> None:
        cfg = self.config
        cid = self.cid
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)  # resetSimulation leaves gravity at 0
        p.setTimeStep(1.0 / cfg.physics_hz, physicsClientId=cid)
        p.setPhysicsEngineParameter(
            numSolverIterations=cfg.solver_iterations,
            enableConeFriction=int(cfg.cone_friction),
            physicsClientId=cid,
        )
        if cfg.gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=cid)
        self.floor, self.obstacles = build_world(cid, self.world)
        faults = self.faults
        odometry = _faulty_odometry(cfg.odometry, faults, cfg.robot.wheel_separation)
        self.robot = Robot(cid, cfg.robot, odometry, start, odom_rng)
        self.lidar = Lidar(
            cid, self.robot.body, self.robot.lidar_link, cfg.lidar, lidar_rng, faults.lidar, self._fault_rng
        )
        self._patches = [sp for sp in faults.wheels.slip_patches if sp.center is not None]
        self._events = sorted(faults.events, key=lambda e: e.at_s)
        self._next_event = 0
        self._added: dict[str, tuple[int, Box]] = {}  # boxes and closed doors, by name
        self.event_log: list[tuple[float, str]] = []
        self._latency_steps = round(faults.lidar.latency_s * cfg.physics_hz)
        self._in_flight: list[tuple[int, Scan, Pose2D]] = []
        self.bumper = CollisionMonitor(cid, self.robot.body, self.obstacles, cfg.collision_gap)
        for _ in range(SETTLE_STEPS):
            p.stepSimulation(physicsClientId=cid)
        self.robot.zero_encoders()
        self.odometry = WheelOdometry(
            cfg.robot.wheel_radius,
            cfg.robot.wheel_separation,
            cfg.odometry.ticks_per_revolution,
            initial=self.robot.true_pose(),
        )
        self.steps = 0  # physics steps since time zero; time is derived from it, never summed
        self.clearance_now = self._clearance()
        self.min_clearance = self.clearance_now
        # The base is a disc centred on base_link, so turning cannot bring it closer to anything:
        # in one control period the gap shrinks by at most the distance driven. While the gap is
        # wider than that (with a margin for the physics solver), no contact can happen in the
        # period and the per-step contact query is skipped.
        self._contact_free_gap = 1.5 * cfg.robot.limits.max_linear / cfg.control_hz + 0.01
        self.last_scan = self._take_scan()

    # -- clock ----------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.steps / self.config.physics_hz

    @property
    def control_period(self) -> float:
        return 1.0 / self.config.control_hz

    # -- stepping -------------------------------------------------------------------------------

    def _take_scan(self) -> ScanRecord:
        ticks = self.robot.read_encoders()
        odom = self.odometry.update(*ticks)
        scan = self.lidar.scan(self.time)
        return ScanRecord(scan, odom, self.robot.true_pose())

    def _scan_arrivals(self) -> list[ScanRecord]:
        """A revolution ends on this step: its scan is taken now and arrives after the lidar's
        latency, paired with the odometry of its arrival (what a late driver gives the robot)."""
        if self._latency_steps == 0:
            return [self._take_scan()] if self.steps % self.config.scan_steps == 0 else []
        if self.steps % self.config.scan_steps == 0:
            due = self.steps + self._latency_steps
            self._in_flight.append((due, self.lidar.scan(self.time), self.true_pose()))
        arrived = []
        while self._in_flight and self._in_flight[0][0] <= self.steps:
            _, scan, truth = self._in_flight.pop(0)
            odom = self.odometry.update(*self.robot.read_encoders())
            arrived.append(ScanRecord(scan, odom, truth))
        return arrived

    # -- faults ---------------------------------------------------------------------------------

    def _slip(self) -> None:
        traction = []
        for x, y in self.robot.wheel_contacts():
            t = 1.0
            for patch in self._patches:
                if math.hypot(x - patch.center[0], y - patch.center[1]) <= patch.radius:
                    t = min(t, patch.traction)
            traction.append(t)
        self.robot.set_traction(*traction)

    def _play_events(self) -> bool:
        """Apply every event whose time has come; whether any did."""
        played = False
        while self._next_event < len(self._events) and self.time >= self._events[self._next_event].at_s:
            self._apply(self._events[self._next_event])
            self._next_event += 1
            played = True
        return played

    def _apply(self, event: FaultEvent) -> None:
        action = event.action
        if action == "add_box":
            b = event.add_box
            if b.center is None:
                return  # placed on a path the simulation was not given
            name = b.name or f"box[{len(self.event_log)}]"
            self._add(name, Box(b.center, tuple(b.size), b.yaw, b.height, name))
            text = f"box {name} appears at ({b.center[0]:.2f}, {b.center[1]:.2f})"
        elif action == "close":
            self._add(event.close, self.base_world.door(event.close).panel())
            text = f"door {event.close} closes"
        elif action in ("remove", "open"):
            name = getattr(event, action)
            if name in self._added:
                body, _ = self._added.pop(name)
                p.removeBody(body, physicsClientId=self.cid)
                del self.bumper.obstacles[body]
                self._rebuild_world()
            text = f"box {name} leaves" if action == "remove" else f"door {name} opens"
        else:
            k = event.kidnap
            self.robot.carry_to(Pose2D(k.x, k.y, k.yaw))
            text = f"robot carried to ({k.x:.2f}, {k.y:.2f}, {k.yaw:.2f})"
        self.event_log.append((self.time, text))

    def _add(self, name: str, box: Box) -> None:
        if name in self._added:
            return  # already there (a door closed twice)
        from tnapf_sim.world.spec import _pieces

        (piece,) = _pieces((), (box,))
        body = piece_body(self.cid, piece)
        self.bumper.obstacles[body] = f"{name} (fault event)"
        self._added[name] = (body, box)
        self._rebuild_world()

    def _rebuild_world(self) -> None:
        boxes = tuple(box for _, box in self._added.values())
        self.world = self.base_world.with_obstacles(self.base_world.obstacles + boxes)

    def step(self, command: Twist2D) -> SimStep:
        """Run one control period with ``command`` (limited by the base driver)."""
        cfg = self.config
        cid = self.cid
        self.robot.command(command)
        dt = 1.0 / cfg.physics_hz
        scan_steps = cfg.scan_steps
        scans: list[ScanRecord] = []
        touching = False
        check_contacts = self.clearance_now <= self._contact_free_gap or self.bumper.in_episode
        for _ in range(cfg.control_steps):
            if self._patches:
                self._slip()
            self.robot.actuate(dt)
            p.stepSimulation(physicsClientId=cid)
            self.steps += 1
            if self._next_event < len(self._events) and self._play_events():
                check_contacts = True  # something appeared (or the robot moved) mid-period
            if check_contacts:
                touching |= self.bumper.check(self.time, self.robot.true_pose)
            if self._latency_steps:
                scans.extend(self._scan_arrivals())
            elif self.steps % scan_steps == 0:
                scans.append(self._take_scan())
        if scans:
            self.last_scan = scans[-1]
        odom = self.odometry.update(*self.robot.read_encoders())
        self.clearance_now = self._clearance()
        self.min_clearance = min(self.min_clearance, self.clearance_now)
        return SimStep(self.time, self.robot.executed, odom, self.robot.true_pose(), tuple(scans), touching)

    # -- state ----------------------------------------------------------------------------------

    def true_pose(self) -> Pose2D:
        return self.robot.true_pose()

    def odom_pose(self) -> Pose2D:
        return self.odometry.pose

    @property
    def collisions(self) -> tuple[CollisionEpisode, ...]:
        return self.bumper.all_episodes()

    def _clearance(self) -> float:
        pose = self.robot.true_pose()
        return self.world.clearance(pose.x, pose.y) - self.config.robot.base_radius

    def clearance(self) -> float:
        """Gap (m) between the base's outline and the nearest solid now; negative when overlapping.

        Computed from the world's exact geometry at the true pose (the base is a disc of
        ``base_radius``), which is what the contacts are judged against too.
        """
        return self.clearance_now

    def close(self) -> None:
        if getattr(self, "cid", -1) >= 0:
            try:
                p.disconnect(physicsClientId=self.cid)
            except p.error:
                pass
            self.cid = -1

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()

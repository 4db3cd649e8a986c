"""Simulator settings as frozen dataclasses; defaults are the Kobuki's and the RPLidar A1's."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from tnapf_sim.config_tree import require_count, require_non_negative, require_positive
from tnapf_sim.control.limits import VelocityLimits
from tnapf_sim.defaults import KOBUKI_RADIUS
from tnapf_sim.types import Footprint


@dataclass(frozen=True)
class RobotConfig:
    """The base. Geometry must match the URDF, which the simulator checks when it loads it.

    Attributes:
        urdf: file name in ``robots/`` or a path.
        wheel_radius, wheel_separation, base_radius: metres (Kobuki: 0.035, 0.230, 0.176);
            ``base_radius`` is the base's collision cylinder, checked against the URDF's, and
            the robot's one footprint (:attr:`footprint`).
        limits: what the base driver lets through (Kobuki driver defaults).
        wheel_torque: most torque a wheel motor applies to reach its speed (N m).
    """

    urdf: str = "kobuki.urdf"
    wheel_radius: float = 0.035
    wheel_separation: float = 0.230
    base_radius: float = KOBUKI_RADIUS
    limits: VelocityLimits = field(default_factory=VelocityLimits)
    wheel_torque: float = 1.0

    def __post_init__(self) -> None:
        require_positive("robot", self, "wheel_radius", "wheel_separation", "base_radius", "wheel_torque")

    @property
    def footprint(self) -> Footprint:
        """The base's footprint, unpadded (Nav2's robot_radius): what the costmap pads and the
        collision monitor, the command check and the figures take the robot's size from."""
        return Footprint(robot_radius=self.base_radius)


@dataclass(frozen=True)
class OdometryConfig:
    """Wheel encoders and their errors.

    Attributes:
        ticks_per_revolution: encoder resolution (Kobuki: 52 ticks x 49.583 gear = 2578.33).
        wheel_noise: random-walk error of each wheel's measured travel, in metres per square root
            of metre travelled (independent of the update rate).
        wheel_scale_error: systematic error of the (left, right) wheel's measured travel as a
            fraction, the way a slightly wrong wheel radius or tyre wear shows up.
    """

    ticks_per_revolution: float = 2578.33
    wheel_noise: float = 0.005
    wheel_scale_error: tuple[float, float] = (0.001, -0.001)

    def __post_init__(self) -> None:
        require_positive("odometry", self, "ticks_per_revolution")
        require_non_negative("odometry", self, "wheel_noise")
        if len(self.wheel_scale_error) != 2 or not all(
            math.isfinite(e) and abs(e) < 0.5 for e in self.wheel_scale_error
        ):
            raise ValueError(
                "odometry.wheel_scale_error must be two fractions in (-0.5, 0.5), "
                f"got {self.wheel_scale_error}"
            )

    def noiseless(self) -> OdometryConfig:
        return replace(self, wheel_noise=0.0, wheel_scale_error=(0.0, 0.0))


@dataclass(frozen=True)
class LidarConfig:
    """A 360-degree scanning range finder (defaults: RPLidar A1M8 datasheet).

    Attributes:
        beams: beams per revolution, evenly spaced from -pi (1 degree apart for 360).
        range_min, range_max: reported range window (m); returns outside it are flagged invalid.
        rate_hz: revolutions per second (the A1 does 1-10 Hz, 5.5 typical).
        noise_fraction: standard deviation of the range error as a fraction of the range.
        noise_min: lower bound of that standard deviation (m), the sensor's resolution.
        dropout: probability that a beam returns nothing (reported as NaN).
        threads: ``rayTestBatch`` threads; 0 uses every core (one in a process that shares the
            cores with sibling workers: ``sim.lidar.share_the_cores``).
    """

    beams: int = 360
    range_min: float = 0.15
    range_max: float = 12.0
    rate_hz: float = 5.5
    noise_fraction: float = 0.01
    noise_min: float = 0.0005
    dropout: float = 0.01
    threads: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.beams, int) or not 1 <= self.beams <= 100_000:
            raise ValueError(f"lidar.beams must be an integer in [1, 100000], got {self.beams}")
        require_positive("lidar", self, "range_min", "range_max")
        if self.range_max <= self.range_min:
            raise ValueError(f"lidar.range_max ({self.range_max}) must exceed range_min ({self.range_min})")
        if not (math.isfinite(self.rate_hz) and 1.0 <= self.rate_hz <= 10.0):
            raise ValueError(f"lidar.rate_hz must be within the A1's 1-10 Hz, got {self.rate_hz}")
        require_non_negative("lidar", self, "noise_fraction", "noise_min")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"lidar.dropout must be a probability in [0, 1), got {self.dropout}")
        require_count("lidar", self, "threads", minimum=0)

    def noiseless(self) -> LidarConfig:
        return replace(self, noise_fraction=0.0, noise_min=0.0, dropout=0.0)


@dataclass(frozen=True)
class SimConfig:
    """Rates and sensors of one simulation.

    Attributes:
        physics_hz: physics steps per simulated second.
        control_hz: command updates per second; must divide ``physics_hz`` exactly.
        gui: open PyBullet's window instead of the headless DIRECT client.
        collision_gap: contact-free time (s) that ends a collision episode, so that a robot
            grinding along a wall counts one episode, not one per physics step it bounces.
        solver_iterations: Bullet constraint-solver iterations per physics step. PyBullet's
            default is 50; 20 keeps wheel odometry as exact (noiseless: within 0.5 degrees and
            1.5 cm on the spin, stop-and-turn and arc checks) at two thirds of the cost.
        cone_friction: Bullet's exact friction cone instead of its pyramid approximation; the
            same checks pass either way and the pyramid is about 10 % cheaper.
    """

    physics_hz: int = 240
    control_hz: int = 20
    gui: bool = False
    robot: RobotConfig = field(default_factory=RobotConfig)
    lidar: LidarConfig = field(default_factory=LidarConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    collision_gap: float = 0.25
    solver_iterations: int = 20
    cone_friction: bool = False

    def __post_init__(self) -> None:
        require_count("sim", self, "physics_hz", "control_hz")
        if self.physics_hz % self.control_hz:
            raise ValueError(
                f"sim.control_hz ({self.control_hz}) must divide physics_hz ({self.physics_hz}) so that "
                "every command lasts a whole number of physics steps"
            )
        _ = self.scan_steps  # raises if the lidar rate is not reachable
        require_count("sim", self, "solver_iterations")
        require_non_negative("sim", self, "collision_gap")

    @property
    def control_steps(self) -> int:
        """Physics steps per control period."""
        return self.physics_hz // self.control_hz

    @property
    def scan_steps(self) -> int:
        """Physics steps per lidar revolution.

        A scan is taken on a physics step, so its period is rounded to whole steps (5.5 Hz at
        240 Hz physics becomes 44 steps, 5.4545 Hz). The rounding may move the rate by at most 1 %;
        past that the rates do not fit and the configuration is refused.
        """
        steps = max(1, round(self.physics_hz / self.lidar.rate_hz))
        actual = self.physics_hz / steps
        if abs(actual - self.lidar.rate_hz) > 0.01 * self.lidar.rate_hz:
            raise ValueError(
                f"lidar.rate_hz {self.lidar.rate_hz} is not within 1 % of a whole number of physics steps "
                f"at physics_hz {self.physics_hz} (nearest: {actual:.4g} Hz)"
            )
        return steps

    @property
    def lidar_hz(self) -> float:
        """The scan rate actually simulated."""
        return self.physics_hz / self.scan_steps

    def noiseless(self) -> SimConfig:
        """The same simulation with every sensor error switched off."""
        return replace(self, lidar=self.lidar.noiseless(), odometry=self.odometry.noiseless())

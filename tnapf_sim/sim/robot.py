"""The Kobuki-like base in PyBullet: twist commands in, encoder ticks and true pose out."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p

from tnapf_sim.control.limits import limit_twist, wheel_speeds
from tnapf_sim.errors import InputFileError
from tnapf_sim.resources import data_dir
from tnapf_sim.sim.config import OdometryConfig, RobotConfig
from tnapf_sim.types import Pose2D, Twist2D

_WHEELS = ("wheel_left_joint", "wheel_right_joint")
_LIDAR_LINK = "lidar_link"


def _urdf_path(name: str) -> Path:
    path = Path(name)
    if not path.is_absolute() and not path.exists():
        path = data_dir("robots") / name
    if not path.is_file():
        raise InputFileError(f"{path}: robot URDF not found")
    return path


def yaw_of(quaternion) -> float:
    x, y, z, w = quaternion
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class Robot:
    """One differential-drive robot in a PyBullet client.

    Args:
        cid: PyBullet client id.
        config: base geometry and limits; checked against the URDF.
        odometry: encoder model.
        start: initial pose on the floor.
        rng: generator for the encoder errors.
    """

    def __init__(
        self,
        cid: int,
        config: RobotConfig,
        odometry: OdometryConfig,
        start: Pose2D,
        rng: np.random.Generator,
    ) -> None:
        self.cid = cid
        self.config = config
        self.odometry_config = odometry
        self._rng = rng
        urdf = _urdf_path(config.urdf)
        self.body = p.loadURDF(
            str(urdf),
            basePosition=[start.x, start.y, 0.001],
            baseOrientation=p.getQuaternionFromEuler([0.0, 0.0, start.yaw]),
            flags=p.URDF_USE_IMPLICIT_CYLINDER,
            physicsClientId=cid,
        )
        joints: dict[str, int] = {}
        links: dict[str, int] = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=cid)):
            info = p.getJointInfo(self.body, j, physicsClientId=cid)
            joints[info[1].decode()] = j
            links[info[12].decode()] = j
        missing = [n for n in _WHEELS if n not in joints] + (
            [_LIDAR_LINK] if _LIDAR_LINK not in links else []
        )
        if missing:
            raise InputFileError(f"{urdf}: robot lacks {', '.join(missing)}")
        self.wheel_joints = [joints[n] for n in _WHEELS]
        self.lidar_link = links[_LIDAR_LINK]
        self._check_geometry(urdf)
        # PyBullet reports the base's centre-of-mass frame; keep the inverse of its offset to get
        # back to base_link, the frame on the floor between the wheels.
        dyn = p.getDynamicsInfo(self.body, -1, physicsClientId=cid)
        self._com_to_link = p.invertTransform(dyn[3], dyn[4])
        self.base_friction = [
            p.getDynamicsInfo(self.body, j, physicsClientId=cid)[1] for j in self.wheel_joints
        ]
        self._traction = [1.0, 1.0]
        self.executed = Twist2D()
        self.target = Twist2D()
        self._motors_set = False
        self._wheel_angles = [0.0, 0.0]
        self._reported_angles = [0.0, 0.0]
        self.actuate(0.0)

    def _check_geometry(self, urdf: Path) -> None:
        """Refuse a URDF whose wheels differ from the kinematics the commands are computed with,
        or whose base differs from the footprint the costmap and the monitor plan for."""
        cid = self.cid
        self._check_base(urdf)
        ys = [p.getJointInfo(self.body, j, physicsClientId=cid)[14][1] for j in self.wheel_joints]
        separation = abs(ys[0] - ys[1])
        radii = [
            p.getCollisionShapeData(self.body, j, physicsClientId=cid)[0][3][1] for j in self.wheel_joints
        ]
        cfg = self.config
        if abs(separation - cfg.wheel_separation) > 1e-6 or any(
            abs(r - cfg.wheel_radius) > 1e-6 for r in radii
        ):
            raise InputFileError(
                f"{urdf}: wheels are {radii[0]:g} m in radius and {separation:g} m apart, but the robot "
                f"configuration says {cfg.wheel_radius:g} m and {cfg.wheel_separation:g} m"
            )

    def _check_base(self, urdf: Path) -> None:
        cid = self.cid
        cylinders = [
            shape[3][1]  # a cylinder's dimensions are (length, radius, 0)
            for shape in p.getCollisionShapeData(self.body, -1, physicsClientId=cid)
            if shape[2] == p.GEOM_CYLINDER
        ]
        if not cylinders:
            raise InputFileError(
                f"{urdf}: the base link has no collision cylinder to check the footprint against"
            )
        radius = max(cylinders)
        want = self.config.base_radius
        if abs(radius - want) > 1e-6:
            raise InputFileError(
                f"{urdf}: the base's collision cylinder is {radius:g} m in radius, but robot.base_radius "
                f"(the footprint's robot_radius) is {want:g} m"
            )

    # -- commands -------------------------------------------------------------------------------

    def command(self, twist: Twist2D) -> None:
        """Set the twist the base should reach; :meth:`actuate` ramps towards it."""
        if not (math.isfinite(twist.v) and math.isfinite(twist.omega)):
            raise ValueError(f"velocity command must be finite, got v={twist.v}, omega={twist.omega}")
        self.target = twist

    def actuate(self, dt: float) -> Twist2D:
        """Ramp the executed twist towards the target over ``dt`` and set the wheel motors.

        Called every physics step, so the wheels see a smooth ramp as from a base driver's velocity
        smoother. Stepping the motor targets once per control period instead makes the velocity
        motors jump by a whole period's acceleration within one physics step, which needs more
        force than the tyres' friction and makes the wheels slip (measured: 2.5 degrees of
        odometry error when stopping into a spin).
        """
        if self._motors_set and self.executed == self.target:
            return self.executed  # cruising: nothing to ramp, motors already set
        cfg = self.config
        executed = limit_twist(self.target, self.executed, dt, cfg.limits, cfg.wheel_separation)
        if executed != self.executed or not self._motors_set:
            self.executed = executed
            left, right = wheel_speeds(executed, cfg.wheel_radius, cfg.wheel_separation)
            p.setJointMotorControlArray(
                self.body,
                self.wheel_joints,
                p.VELOCITY_CONTROL,
                targetVelocities=[left, right],
                forces=[cfg.wheel_torque, cfg.wheel_torque],
                physicsClientId=self.cid,
            )
            self._motors_set = True
        return self.executed

    def set_traction(self, left: float, right: float) -> None:
        """Each tyre's friction as a fraction of its own (a slippery floor under it)."""
        for k, (j, t) in enumerate(zip(self.wheel_joints, (left, right), strict=True)):
            if t != self._traction[k]:
                p.changeDynamics(
                    self.body, j, lateralFriction=self.base_friction[k] * t, physicsClientId=self.cid
                )
                self._traction[k] = t

    def wheel_contacts(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Where the (left, right) tyres touch the floor, in the world (under each wheel's axle)."""
        pose = self.true_pose()
        half = self.config.wheel_separation / 2.0
        dx, dy = -math.sin(pose.yaw) * half, math.cos(pose.yaw) * half
        return (pose.x + dx, pose.y + dy), (pose.x - dx, pose.y - dy)

    def carry_to(self, pose: Pose2D) -> None:
        """Put the robot down at ``pose``, at rest, as someone who picks it up does; the wheels do
        not turn on the way, so the encoders do not see it."""
        cid = self.cid
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=cid)
        link_z = p.multiplyTransforms(pos, orn, *self._com_to_link)[0][2]
        link_orn = p.getQuaternionFromEuler([0.0, 0.0, pose.yaw])
        com_pos, com_orn = p.multiplyTransforms(
            [pose.x, pose.y, link_z], link_orn, *p.invertTransform(*self._com_to_link)
        )
        p.resetBasePositionAndOrientation(self.body, com_pos, com_orn, physicsClientId=cid)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=cid)

    # -- ground truth ---------------------------------------------------------------------------

    def true_pose(self) -> Pose2D:
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        lpos, lorn = p.multiplyTransforms(pos, orn, *self._com_to_link)
        return Pose2D(lpos[0], lpos[1], yaw_of(lorn))

    def true_twist(self) -> Twist2D:
        """Forward speed and turn rate of the base as PyBullet moves it."""
        lin, ang = p.getBaseVelocity(self.body, physicsClientId=self.cid)
        yaw = self.true_pose().yaw
        return Twist2D(lin[0] * math.cos(yaw) + lin[1] * math.sin(yaw), ang[2])

    def lidar_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3x3 rotation of the lidar's optical frame."""
        state = p.getLinkState(
            self.body, self.lidar_link, computeForwardKinematics=1, physicsClientId=self.cid
        )
        rot = np.array(p.getMatrixFromQuaternion(state[5], physicsClientId=self.cid)).reshape(3, 3)
        return np.array(state[4]), rot

    # -- encoders -------------------------------------------------------------------------------

    def zero_encoders(self) -> None:
        """Start counting from the wheels' present angles (used once the robot has settled)."""
        states = p.getJointStates(self.body, self.wheel_joints, physicsClientId=self.cid)
        self._wheel_angles = [states[0][0], states[1][0]]
        self._reported_angles = [0.0, 0.0]

    def read_encoders(self) -> tuple[int, int]:
        """Absolute tick counts (left, right), with the configured travel errors.

        The error is added to each increment of wheel rotation, scaled so that its variance grows
        with the distance rolled, not with how often the encoders are read.
        """
        states = p.getJointStates(self.body, self.wheel_joints, physicsClientId=self.cid)
        cfg = self.odometry_config
        r = self.config.wheel_radius
        noise = self._rng.standard_normal(2).tolist() if cfg.wheel_noise > 0.0 else (0.0, 0.0)
        ticks = []
        for k in (0, 1):
            angle = states[k][0]
            delta = angle - self._wheel_angles[k]
            self._wheel_angles[k] = angle
            noisy = delta * (1.0 + cfg.wheel_scale_error[k])
            noisy += cfg.wheel_noise * math.sqrt(abs(delta) * r) * noise[k] / r
            self._reported_angles[k] += noisy
            ticks.append(math.floor(self._reported_angles[k] * cfg.ticks_per_revolution / (2.0 * math.pi)))
        return ticks[0], ticks[1]

"""PyBullet simulation (world, robot, lidar, camera): the only package that imports pybullet."""

# isort: off
from tnapf_sim.sim import _quiet_import  # noqa: F401  (first: keeps pybullet's banner off stderr)

# isort: on

from tnapf_sim.sim.config import LidarConfig, OdometryConfig, RobotConfig, SimConfig
from tnapf_sim.sim.contacts import CollisionEpisode
from tnapf_sim.sim.simulation import ScanRecord, SimStep, Simulation, StartPoseError

__all__ = [
    "CollisionEpisode",
    "LidarConfig",
    "OdometryConfig",
    "RobotConfig",
    "ScanRecord",
    "SimConfig",
    "SimStep",
    "Simulation",
    "StartPoseError",
]

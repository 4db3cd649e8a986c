"""gmapping-lite: grid SLAM from lidar scans and wheel odometry (pure numpy / numba)."""

from tnapf_sim.slam.config import GmappingConfig
from tnapf_sim.slam.rbpf import GmappingLite, MapExtent, UpdateInfo

__all__ = ["GmappingConfig", "GmappingLite", "MapExtent", "UpdateInfo"]

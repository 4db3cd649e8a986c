"""Pose estimation: wheel odometry (and, with navigation, scan-to-map correction)."""

from pathlib import Path

from tnapf_sim.kernel_cache import key_cache_on_content

_HERE = Path(__file__).resolve().parent
# the matcher's kernels inline hill_climb from its own file: both files key the cache
key_cache_on_content(_HERE, [_HERE / "hill_climb.py", _HERE / "map_matcher.py"])

from tnapf_sim.localization.odometry import WheelOdometry  # noqa: E402 - after the cache is keyed

__all__ = ["WheelOdometry"]

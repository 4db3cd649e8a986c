"""tnapf_sim: grid path planning (8-neighbour A*, ROS global_planner, the TNAPF planner) on a
simulated Kobuki.

The top-level names load on first use, so that ``import tnapf_sim`` (and every lower layer) needs
neither the simulator nor gymnasium nor matplotlib. The gymnasium environment registers itself
when ``tnapf_sim.envs`` is imported, which ``gymnasium.make("tnapf_sim.envs:tnapf_sim/Nav-v0")``
does.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "OccupancyGrid": "tnapf_sim.grid.occupancy",
    "CostGrid": "tnapf_sim.grid.costmap",
    "PlanResult": "tnapf_sim.planning",
    "available_planners": "tnapf_sim.planning",
    "plan": "tnapf_sim.planning",
}
__all__ = [*_EXPORTS, "__version__"]


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'tnapf_sim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)

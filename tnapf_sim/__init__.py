"""tnapf_sim: grid path planning (8-neighbour A*, the TNAPF planner) on a simulated Kobuki."""

from tnapf_sim import envs as _envs  # noqa: F401  (registers tnapf_sim/Nav-v0 with gymnasium)
from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.planning import PlanResult, available_planners, plan

__version__ = "0.1.0"
__all__ = ["OccupancyGrid", "PlanResult", "available_planners", "plan", "__version__"]

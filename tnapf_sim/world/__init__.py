"""World files: schema, validation, solid geometry and the ground-truth raster."""

from tnapf_sim.world.raster import rasterize, rasterize_like
from tnapf_sim.world.spec import WorldSpec, available_worlds, load_world, resolve_world

__all__ = ["WorldSpec", "available_worlds", "load_world", "rasterize", "rasterize_like", "resolve_world"]

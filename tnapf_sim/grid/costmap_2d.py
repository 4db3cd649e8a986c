"""A layered costmap in the manner of Nav2's ``Costmap2D`` / ``LayeredCostmap``.

Ordered layers each update a master grid of costmap_2d cost values in turn: the static map, the
inflation of its obstacles, and what the scans show (the obstacle layer). The navigator feeds it
scans (:meth:`Costmap2D.update`) and clears it in a recovery (:meth:`Costmap2D.clear`); planners
take :meth:`Costmap2D.cost_grid` (or any object with a ``cost_grid()`` method).

Equalities the tests hold it to:

- static + inflation layers alone give exactly :func:`~tnapf_sim.grid.costmap.make_cost_grid`'s
  costs and binary grid with the same settings (the inscribed radius being the padded
  footprint's);
- with the default order (static, inflation, obstacle) the obstacle layer's marks are blocked out
  to the inscribed radius plus half a cell and not inflated beyond: the drive's practice, where a
  replan saw the static map's costs with the obstacle layer's grown marks made lethal.
  ``cost_grid(blocked_as_lethal=True)`` is bit for bit the grid the drive has replanned on.

How it differs from Nav2: Nav2 orders static, obstacle, inflation, so that marks are inflated as
the map is (give ``plugins=("static_layer", "obstacle_layer", "inflation_layer")`` for that); it
pads a radius footprint as a 16-gon (ours is the exact disc); and it has no setting that makes
unknown space lethal (``unknown_is_blocked``, our default). The master grid is composed whole,
when a layer's contribution has changed and the costs are next read, not within update bounds.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np

from tnapf_sim.errors import ConfigError, suggest
from tnapf_sim.grid.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    CostGrid,
    resample,
)
from tnapf_sim.grid.costmap_config import CostmapConfig
from tnapf_sim.grid.layers import InflationLayer, Layer, ObstacleLayer, StaticLayer
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.types import Footprint, Pose2D, Scan


def default_layers(
    config: CostmapConfig, explained: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
) -> list[Layer]:
    """The layers ``config.plugins`` names, in its order."""
    make = {
        "static_layer": StaticLayer,
        "inflation_layer": InflationLayer,
        "obstacle_layer": lambda: ObstacleLayer(explained),
    }
    return [make[name]() for name in config.plugins]


class Costmap2D:
    """The planning costmap: a master grid of costmap_2d values made by ordered layers.

    Args:
        static_grid: the built or loaded map; resampled to ``config.resolution`` as
            :func:`~tnapf_sim.grid.costmap.resample` does (conservatively).
        footprint: the robot's (unpadded) footprint, e.g. ``RobotConfig().footprint``; it is
            padded by ``config.footprint_padding`` and gives the inscribed radius.
        config: the costmap's settings.
        layers: the layers in update order; default: those ``config.plugins`` names.
        explained: for the default obstacle layer: distance (m) from points to the nearest
            mapped obstacle (the localiser's ``distance_to_map``); see :class:`ObstacleLayer`.

    Raises:
        ConfigError: ``inflation_radius`` below the inscribed radius, a padding given twice, two
            layers of one name.
        GridError: a resolution that is no whole multiple of the map's.
    """

    def __init__(
        self,
        static_grid: OccupancyGrid,
        footprint: Footprint,
        config: CostmapConfig | None = None,
        layers: Iterable[Layer] | None = None,
        explained: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    ) -> None:
        self.config = config or CostmapConfig()
        self.footprint = self.config.padded(footprint)
        self.source = static_grid
        self.geometry = resample(static_grid, self.config.resolution)
        self.layers: tuple[Layer, ...] = tuple(
            default_layers(self.config, explained) if layers is None else layers
        )
        names = [layer.name for layer in self.layers]
        if len(set(names)) != len(names):
            raise ConfigError(f"costmap layers must have distinct names, got {names}")
        for layer in self.layers:
            layer.initialize(self)
        self._master = np.zeros(self.geometry.shape, np.uint8)
        self._composed: tuple | None = None

    # -- geometry and settings ----------------------------------------------------------------

    @property
    def resolution(self) -> float:
        return self.geometry.resolution

    @property
    def shape(self) -> tuple[int, int]:
        return self.geometry.shape

    @property
    def inscribed_radius(self) -> float:
        """The padded footprint's inscribed radius (m): cells this near a lethal one cost 253."""
        return self.footprint.inscribed_radius

    @property
    def unknown(self) -> np.ndarray:
        """Cells the static map does not know."""
        return self.geometry.unknown

    def layer(self, name: str) -> Layer:
        """The layer called ``name``.

        Raises:
            KeyError: no layer has that name (the message lists them).
        """
        for layer in self.layers:
            if layer.name == name:
                return layer
        names = [layer.name for layer in self.layers]
        raise KeyError(f"no costmap layer {name!r} (layers: {', '.join(names)}){suggest(name, names)}")

    # -- updates --------------------------------------------------------------------------------

    def update(self, scan: Scan | None = None, pose: Pose2D | None = None) -> bool:
        """Give every layer a scan taken at ``pose`` (the robot's estimate); whether any layer's
        costs changed."""
        changed = False
        for layer in self.layers:
            changed |= bool(layer.update(scan, pose))
        return changed

    def clear(self, layer_name: str | None = None) -> bool:
        """Reset one layer, or without a name every clearable one (Nav2's clear costmap
        behaviour: the obstacle layer); whether anything was cleared."""
        targets = [self.layer(layer_name)] if layer_name else [x for x in self.layers if x.clearable]
        cleared = False
        for layer in targets:
            cleared |= bool(layer.reset())
        return cleared

    # -- what planners read ---------------------------------------------------------------------

    @property
    def costs(self) -> np.ndarray:
        """The master grid: ``(H, W)`` uint8 costmap_2d values, read-only, ``[row, col]``."""
        revisions = tuple(getattr(layer, "revision", None) for layer in self.layers)
        if self._composed != revisions or None in revisions:
            master = np.zeros(self.geometry.shape, np.uint8)
            for layer in self.layers:
                layer.update_costs(master)
            master.setflags(write=False)
            self._master = master
            self._composed = revisions
        return self._master

    @property
    def blocked(self) -> np.ndarray:
        """Cells a point robot must not enter: lethal or inscribed (253 or 254). Unknown cells
        are among them when ``unknown_is_blocked`` (they are lethal then)."""
        costs = self.costs
        return (costs == INSCRIBED_INFLATED_OBSTACLE) | (costs == LETHAL_OBSTACLE)

    @property
    def grid(self) -> OccupancyGrid:
        """The binary view the binary planners search: UNKNOWN where the static map is unknown,
        OCCUPIED where the cost is 253 or more, FREE elsewhere (as ``CostGrid.grid``)."""
        cells = np.where(
            self.unknown, UNKNOWN, np.where(self.costs >= INSCRIBED_INFLATED_OBSTACLE, OCCUPIED, FREE)
        ).astype(np.uint8)
        return self.geometry.with_cells(cells)

    def cost_grid(self, blocked_as_lethal: bool = False) -> CostGrid:
        """The costs and the binary view as a :class:`~tnapf_sim.grid.costmap.CostGrid`.

        ``blocked_as_lethal``: every blocked cell lethal (254, inscribed ones too) and a binary
        grid of blocked and free cells only (unknown cells blocked or free as
        ``unknown_is_blocked`` says): exactly the grid the drive has built by hand for a replan.
        Every planner at its defaults plans the same on either; they differ for a cost-aware
        planner told that only 254 is lethal.
        """
        cfg = self.config
        if blocked_as_lethal:
            blocked = self.blocked
            costs = np.where(blocked, LETHAL_OBSTACLE, self.costs).astype(np.uint8)
            grid = OccupancyGrid.from_blocked(blocked, self.resolution, self.geometry.origin)
        else:
            costs, grid = self.costs.copy(), self.grid
        return CostGrid(costs, grid, self.inscribed_radius, cfg.inflation_radius, cfg.cost_scaling_factor)

"""The layers of a :class:`~tnapf_sim.grid.costmap_2d.Costmap2D`, after Nav2's costmap plugins.

Each layer writes into the master cost grid in turn (Nav2's ``updateCosts``); a layer that takes
sensor data does so in :meth:`Layer.update` (Nav2's ``updateBounds``) and says whether its
contribution changed. A layer bumps its ``revision`` whenever what it would write changes, so the
costmap composes the master grid again only then.

A layer of one's own implements :class:`Layer` (subclassing :class:`LayerBase` gives the optional
parts) and is passed in ``Costmap2D(..., layers=[...])``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from scipy import ndimage

from tnapf_sim.grid.costmap import LETHAL_OBSTACLE, NO_INFORMATION, inflate_lethal
from tnapf_sim.grid.obstacle_layer import ObstacleLayer as _MarkStore
from tnapf_sim.grid.obstacle_layer import speckle_filter
from tnapf_sim.types import Pose2D, Scan

if TYPE_CHECKING:
    from collections.abc import Callable

    from tnapf_sim.grid.costmap_config import CostmapConfig
    from tnapf_sim.grid.occupancy import OccupancyGrid


class LayeredCostmap(Protocol):
    """What a layer sees of the costmap it belongs to (``grid.costmap_2d.Costmap2D``; named here
    as a protocol so that this module does not import the costmap, which imports it)."""

    config: CostmapConfig
    source: OccupancyGrid  # the static map as given
    geometry: OccupancyGrid  # the costmap's cells: the static map resampled
    layers: tuple

    @property
    def inscribed_radius(self) -> float: ...


@runtime_checkable
class Layer(Protocol):
    """What a costmap layer provides.

    Attributes:
        name: how :meth:`Costmap2D.layer` and :meth:`Costmap2D.clear` find it.
        revision: changes whenever what :meth:`update_costs` writes changes (a layer without it
            is composed on every read).
        clearable: whether :meth:`Costmap2D.clear` without a name resets it (Nav2's clear
            costmap behaviour clears the obstacle layer, not the static map).
    """

    name: str
    clearable: bool

    def initialize(self, costmap: LayeredCostmap) -> None:
        """Take the costmap's geometry and settings (Nav2's onInitialize / matchSize)."""

    def update(self, scan: Scan | None, pose: Pose2D | None) -> bool:
        """Take a sensor reading (or none); whether this layer's contribution changed."""

    def update_costs(self, master: np.ndarray) -> None:
        """Write this layer's costs into ``master`` (uint8, in place)."""

    def reset(self) -> bool:
        """Forget what the layer gathered; whether there was anything."""


class LayerBase:
    """Defaults for a :class:`Layer`: no sensor input, nothing to reset, never changes."""

    name = "layer"
    clearable = False

    def __init__(self) -> None:
        self.revision = 0

    def initialize(self, costmap: LayeredCostmap) -> None:
        self.costmap = costmap

    def update(self, scan: Scan | None, pose: Pose2D | None) -> bool:
        return False

    def update_costs(self, master: np.ndarray) -> None:
        raise NotImplementedError

    def reset(self) -> bool:
        return False


class StaticLayer(LayerBase):
    """The built or loaded map, resampled to the costmap's cell (Nav2's static layer).

    Occupied cells are lethal; unknown cells lethal when the costmap's ``unknown_is_blocked``,
    else NO_INFORMATION (255); the rest free. It overwrites the master grid, so it comes first.
    """

    name = "static_layer"

    def initialize(self, costmap: LayeredCostmap) -> None:
        super().initialize(costmap)
        g = costmap.geometry
        unknown_cost = LETHAL_OBSTACLE if costmap.config.unknown_is_blocked else NO_INFORMATION
        costs = np.zeros(g.shape, np.uint8)
        costs[g.unknown] = unknown_cost
        costs[g.occupied] = LETHAL_OBSTACLE
        costs.setflags(write=False)
        self.costs = costs

    def update_costs(self, master: np.ndarray) -> None:
        master[:] = self.costs


class InflationLayer(LayerBase):
    """costmap_2d's inflation of every lethal cell in the master grid so far.

    Costs are :func:`~tnapf_sim.grid.costmap.inflation_cost` of the distance to the nearest
    lethal cell centre, out to ``inflation_radius`` (whole cells), 253 within the padded
    footprint's inscribed radius; a cell keeps the higher of its cost and the inflation's, and
    a NO_INFORMATION cell stays so (as :func:`~tnapf_sim.grid.costmap.make_cost_grid` has it;
    Nav2 would give it the inscribed cost when it lies within the inscribed radius).
    The inflation is computed again only when the lethal cells change.
    """

    name = "inflation_layer"

    def initialize(self, costmap: LayeredCostmap) -> None:
        super().initialize(costmap)
        self._lethal: np.ndarray | None = None
        self._costs: np.ndarray | None = None

    def update_costs(self, master: np.ndarray) -> None:
        lethal = master == LETHAL_OBSTACLE
        if self._lethal is None or not np.array_equal(lethal, self._lethal):
            cm = self.costmap
            self._costs = inflate_lethal(
                lethal, cm.resolution, cm.inscribed_radius, cm.config.inflation_radius,
                cm.config.cost_scaling_factor,
            )  # fmt: skip
            self._lethal = lethal
        # NO_INFORMATION is the largest value, so the maximum keeps unknown cells unknown
        np.maximum(master, self._costs, out=master)


class ObstacleLayer(LayerBase):
    """What the scans show beyond the static map (Nav2's obstacle layer).

    Marking, clearing by ray tracing and the test whether the map explains a return are those of
    :class:`tnapf_sim.grid.obstacle_layer.ObstacleLayer` (unchanged); scans first pass through
    :func:`~tnapf_sim.grid.obstacle_layer.speckle_filter` (idempotent, so a scan the caller has
    filtered already comes out the same).

    Args:
        explained: distance (m) from points (arrays x, y) to the nearest mapped obstacle; the
            localiser's likelihood field gives it. None: the distance to the nearest occupied
            cell of the costmap's source map, looked up per cell.
        grow: True: the marks are written lethal together with every cell whose centre is within
            the inscribed radius plus half a cell of a mark's centre, and not inflated further:
            the drive's practice, for a layer that comes after the inflation layer. False: the
            marks alone are written lethal, for an inflation layer after this one to inflate (Nav2).
            None (the default): True when an inflation layer precedes it in the costmap.
    """

    name = "obstacle_layer"
    clearable = True

    def __init__(self, explained: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                 grow: bool | None = None) -> None:  # fmt: skip
        super().__init__()
        self._explained = explained
        self._grow_setting = grow

    def initialize(self, costmap: LayeredCostmap) -> None:
        super().initialize(costmap)
        cfg = costmap.config
        grow = self._grow_setting
        if grow is None:
            names = [layer.name for layer in costmap.layers]
            grow = "inflation_layer" in names[: names.index(self.name)] if self.name in names else True
        self.grow = grow
        explained = self._explained or _map_distance(costmap)
        radius = costmap.inscribed_radius if grow else 0.0
        g = costmap.geometry
        self.store = _MarkStore(
            g, np.zeros(g.shape, bool), radius, explained, cfg.obstacle_range, cfg.raytrace_range,
            cfg.explained_distance,
        )  # fmt: skip

    @property
    def marks(self) -> np.ndarray:
        """The marked cells (a return ended in each)."""
        return self.store.marks

    @property
    def blocked(self) -> np.ndarray:
        """The cells this layer makes lethal (the marks, grown when ``grow``)."""
        return self.store.blocked

    def update(self, scan: Scan | None, pose: Pose2D | None) -> bool:
        if scan is None or pose is None:
            return False
        distance = self.costmap.config.speckle_distance
        changed = self.store.update(speckle_filter(scan, distance) if distance > 0 else scan, pose)
        self.revision += changed
        return changed

    def force_marks(self, scan: Scan, pose: Pose2D, reach: float) -> None:
        """Mark every return within ``reach`` (m), explained by the map or not (see
        :meth:`tnapf_sim.grid.obstacle_layer.ObstacleLayer.force_marks`)."""
        self.store.force_marks(scan, pose, reach)
        self.revision += 1

    def distance_to_marks(self, xs: np.ndarray, ys: np.ndarray, reach: float) -> np.ndarray:
        """Distance (m) from each point to the nearest marked cell centre within ``reach``."""
        return self.store.distance_to_marks(xs, ys, reach)

    def update_costs(self, master: np.ndarray) -> None:
        master[self.store.blocked] = LETHAL_OBSTACLE

    def reset(self) -> bool:
        had = self.store.clear()
        self.revision += had
        return had


def _map_distance(costmap: LayeredCostmap) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """Distance (m) from points to the nearest occupied cell centre of the costmap's source map,
    taken at the cell each point falls in (points off the map take the nearest edge cell)."""
    g = costmap.source
    occupied = g.occupied
    field = (
        ndimage.distance_transform_edt(~occupied, sampling=g.resolution)
        if occupied.any()
        else np.full(g.shape, np.inf)
    )
    x0, y0 = g.origin[0], g.origin[1]

    def distance(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        rows = np.clip(np.floor((np.asarray(ys) - y0) / g.resolution).astype(int), 0, g.height - 1)
        cols = np.clip(np.floor((np.asarray(xs) - x0) / g.resolution).astype(int), 0, g.width - 1)
        return field[rows, cols]

    return distance

"""The costmap's settings, with Nav2's names and meanings, each default written once."""

from __future__ import annotations

from dataclasses import dataclass

from tnapf_sim.config_tree import require_non_negative, require_positive
from tnapf_sim.defaults import (
    COST_INFLATION_RADIUS,
    COST_SCALING_FACTOR,
    FOOTPRINT_PADDING,
    PLANNING_RESOLUTION,
)
from tnapf_sim.errors import ConfigError, suggest
from tnapf_sim.types import Footprint

#: The layers a :class:`CostmapConfig` can name in ``plugins`` (Nav2's plugin names).
LAYER_NAMES = ("static_layer", "obstacle_layer", "inflation_layer")


@dataclass(frozen=True)
class CostmapConfig:
    """How the planning costmap is built and kept (Nav2's costmap parameters).

    The inscribed radius is no setting: it is the padded footprint's (see
    :class:`tnapf_sim.types.Footprint`), so the robot's configuration stays its one source.

    Attributes:
        resolution: costmap cell (m); the paper's planning cell, 0.1. The static map is
            resampled to it (a whole multiple of the map's own cell).
        footprint_padding: the footprint grows by this (m; Nav2's footprint_padding). The
            default is the margin the planning grid always had: 0.176 m + 0.074 m = 0.25 m. A
            negative padding plans as if the robot were smaller (the drive's command check and
            collision monitor still guard the real one); the padded footprint must keep some size.
        inflation_radius: how far inflation costs reach from a lethal cell (m; Nav2's meaning,
            costmap_2d's default 0.55). Must be at least the inscribed radius.
        cost_scaling_factor: the decay of inflation costs beyond the inscribed radius (1/m;
            costmap_2d's 10; Nav2's nav2_params.yaml uses 3).
        unknown_is_blocked: unknown cells are lethal, and inflated around, so that the robot
            plans only through cells the map knows to be free (the default). False: they cost
            255 (NO_INFORMATION) and are not inflated around, as Nav2's static layer with
            track_unknown_space does; binary planners still treat them as blocked.
        plugins: the layers in the order they update the master grid (Nav2's ``plugins``):
            names from :data:`LAYER_NAMES`. The default puts the obstacle layer after the
            inflation layer, so that what the scans add is blocked out to the inscribed radius
            and not re-inflated: the drive's practice. Nav2's order, ``static_layer,
            obstacle_layer, inflation_layer``, inflates the marks as it inflates the map.
        obstacle_range: returns farther than this are not marked (m; Nav2's 2.5).
        raytrace_range: beams clear cells at most this far (m; Nav2's 3.0).
        explained_distance: a return this close (m) to a mapped obstacle is the map's own, not
            a new obstacle.
        speckle_distance: the obstacle layer keeps a return only if a neighbouring beam's return
            is this close (m) to it (laser_filters' speckle filter); 0 turns the filter off.
    """

    resolution: float = PLANNING_RESOLUTION
    footprint_padding: float = FOOTPRINT_PADDING
    inflation_radius: float = COST_INFLATION_RADIUS
    cost_scaling_factor: float = COST_SCALING_FACTOR
    unknown_is_blocked: bool = True
    plugins: tuple[str, ...] = ("static_layer", "inflation_layer", "obstacle_layer")
    obstacle_range: float = 2.5
    raytrace_range: float = 3.0
    explained_distance: float = 0.15
    speckle_distance: float = 0.1

    def __post_init__(self) -> None:
        require_positive(
            "costmap", self, "resolution", "obstacle_range", "raytrace_range", "explained_distance"
        )
        require_non_negative(
            "costmap",
            self,
            "inflation_radius",
            "cost_scaling_factor",
            "speckle_distance",
        )
        if not isinstance(self.unknown_is_blocked, bool):
            raise ConfigError(
                f"costmap.unknown_is_blocked must be true or false, got {self.unknown_is_blocked!r}"
            )
        plugins = tuple(self.plugins)
        for name in plugins:
            if name not in LAYER_NAMES:
                raise ConfigError(
                    f"costmap.plugins: unknown layer {name!r} (valid: {', '.join(LAYER_NAMES)})"
                    f"{suggest(name, LAYER_NAMES)}"
                )
        if len(set(plugins)) != len(plugins):
            raise ConfigError(f"costmap.plugins names a layer twice: {list(plugins)}")
        if not plugins or plugins[0] != "static_layer":
            # the static layer writes the map over whatever came before it
            raise ConfigError(f"costmap.plugins must begin with static_layer, got {list(plugins)}")
        object.__setattr__(self, "plugins", plugins)

    def padded(self, footprint: Footprint) -> Footprint:
        """``footprint`` padded by ``footprint_padding``, checked against these settings.

        Raises:
            ConfigError: the footprint carries a padding of its own that differs (the padding
                is the costmap's), or ``inflation_radius`` is below the padded footprint's
                inscribed radius (costs must reach at least where the robot touches).
        """
        own = footprint.footprint_padding
        if own not in (0.0, self.footprint_padding):
            raise ConfigError(
                f"costmap.footprint_padding {self.footprint_padding:g} m differs from the footprint's own "
                f"footprint_padding {own:g} m; pad the footprint in one place only"
            )
        padded = footprint.with_padding(self.footprint_padding)
        inscribed = padded.inscribed_radius
        if self.inflation_radius < inscribed:
            raise ConfigError(
                f"costmap.inflation_radius {self.inflation_radius:g} m is below the inscribed radius "
                f"{inscribed:g} m of the padded footprint; raise it to at least that"
            )
        return padded

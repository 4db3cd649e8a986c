"""What every figure shares: the Agg backend, the planners' colours and names, the map's shades."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")  # off screen: reports are made on machines without a display
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from tnapf_sim.experiments.table3 import ROW_OPTIONS, row_name  # noqa: E402

COLOURS = {"global_planner": "#1f5fbf", "tnapf": "#2e9e44", "astar": "#8c564b"}
#: The map's shades, used for both the image and its legend swatches so the two cannot drift apart.
FREE_RGB = (0.86, 0.86, 0.86)
OCCUPIED_RGB = (0.05, 0.05, 0.05)
UNKNOWN_RGB = (0.55, 0.55, 0.55)
INFLATION_RGBA = (0.55, 0.75, 0.95, 0.45)  # Figure 16's light blue inflation


def to_png(fig: Figure) -> bytes:
    """The figure as PNG bytes; the figure is closed (pyplot would otherwise keep it alive)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def planner_label(name: str, options: dict | None = None) -> str:
    """The planner's name as the Table 3 text prints it.

    Args:
        name: the planner's registry name (``"astar"``, ``"tnapf"``, ...).
        options: the options it ran with; None means a Table 3 row's defaults
            (:data:`~tnapf_sim.experiments.table3.ROW_OPTIONS`), which is what a run uses unless told
            otherwise.

    Returns:
        The row name, e.g. ``"A* (octile, optimal)"`` for the reference A*.
    """
    opts = ROW_OPTIONS.get(name, {}) if options is None else options
    return row_name(name, {"options": opts})

"""Report figures, drawn off screen with matplotlib's Agg backend."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")  # off screen: reports are made on machines without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tnapf_sim.grid.occupancy import OccupancyGrid  # noqa: E402

COLOURS = {"astar": "#1f5fbf", "tnapf": "#2e9e44"}
LABELS = {"astar": "A* (Manhattan)", "tnapf": "TNAPF (proposed)"}


def map_with_paths(
    grid: OccupancyGrid,
    costmap: OccupancyGrid,
    paths: dict[str, np.ndarray],
    trajectories: dict[str, np.ndarray],
    start: tuple[float, float],
    goal: tuple[float, float],
    title: str = "",
) -> bytes:
    """PNG bytes of the built map with the inflated obstacles, planned paths and driven tracks,
    laid out like the paper's Figure 16 (grey free space, black obstacles, tinted inflation)."""
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=120)
    x0, y0 = grid.origin[0], grid.origin[1]
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    img = np.full(grid.shape + (3,), 0.55)
    img[grid.free] = (0.86, 0.86, 0.86)
    img[grid.occupied] = (0.05, 0.05, 0.05)
    ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")
    cx0, cy0 = costmap.origin[0], costmap.origin[1]
    c_extent = (cx0, cx0 + costmap.width * costmap.resolution, cy0, cy0 + costmap.height * costmap.resolution)
    inflated = np.zeros(costmap.shape + (4,))
    inflated[costmap.occupied] = (0.55, 0.75, 0.95, 0.45)  # Figure 16's light blue inflation
    ax.imshow(inflated, origin="lower", extent=c_extent, interpolation="nearest")
    for name, pts in paths.items():
        colour = COLOURS.get(name, None)
        ax.plot(pts[:, 0], pts[:, 1], "-", lw=2.0, color=colour, label=f"{LABELS.get(name, name)} plan")
        track = trajectories.get(name)
        if track is not None and len(track):
            ax.plot(
                track[:, 0], track[:, 1], ":", lw=1.4, color=colour, label=f"{LABELS.get(name, name)} driven"
            )
    ax.plot(*start, "o", color="#d62728", ms=8, label="start")
    ax.plot(*goal, "*", color="#d62728", ms=13, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()

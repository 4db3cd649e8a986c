"""Report figures, drawn off screen with matplotlib's Agg backend."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")  # off screen: reports are made on machines without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from tnapf_sim.grid.occupancy import OccupancyGrid  # noqa: E402

COLOURS = {"global_planner": "#1f5fbf", "tnapf": "#2e9e44", "astar": "#8c564b"}
LABELS = {"global_planner": "A* (global_planner)", "tnapf": "TNAPF (proposed)", "astar": "A* (8-neighbour)"}


def _draw_map(ax, grid: OccupancyGrid, free_shade: float = 0.9) -> None:
    """The grid in world coordinates: unknown mid grey, free light grey, occupied black."""
    x0, y0 = grid.origin[0], grid.origin[1]
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    img = np.full(grid.shape + (3,), 0.55)
    img[grid.free] = (free_shade, free_shade, free_shade)
    img[grid.occupied] = (0.05, 0.05, 0.05)
    ax.imshow(img, origin="lower", extent=extent, interpolation="nearest")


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
    _draw_map(ax, grid, free_shade=0.86)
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
    shades = [
        Patch(facecolor=(0.86, 0.86, 0.86), edgecolor="0.6", label="free"),
        Patch(facecolor=(0.05, 0.05, 0.05), label="obstacle"),
        Patch(facecolor=(0.55, 0.55, 0.55), label="unknown"),
        Patch(facecolor=(0.55, 0.75, 0.95, 0.45), label="inflation (inscribed radius)"),
    ]
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=10)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + shades, loc="upper left", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


#: Human names of the Table 1 runs.
RUN_TITLES = {
    "astar_manhattan": "A* (Manhattan, the paper's)",
    "astar_octile": "A* (octile, optimal)",
    "global_planner": "ROS global_planner",
    "tnapf": "TNAPF (proposed)",
}


def search_comparison(grid: OccupancyGrid, results: dict, start, goal, title: str = "") -> bytes:
    """Figure 10 analogue: one panel per planner; cells shaded by how often their cost was
    evaluated (darker = more often), tnapf's virtual obstacles and switching area, the path."""
    fig, axes = plt.subplots(1, len(results), figsize=(4.2 * len(results), 4.9), dpi=110)
    axes = np.atleast_1d(axes)
    for ax, (label, res) in zip(axes, results.items(), strict=True):
        img = np.ones(grid.shape + (3,))
        counts = res.search_counts if res.search_counts is not None else np.zeros(grid.shape)
        if counts.max() > 0:
            shade = np.clip(counts / max(counts.max(), 1), 0, 1)[..., None]
            red = np.array([0.95, 0.55, 0.55]) * (1 - shade) + np.array([0.55, 0.05, 0.05]) * shade
            img = np.where(counts[..., None] > 0, red, img)
        for key, colour in (("switching_area", (0.55, 0.85, 0.55)), ("virtual_obstacles", (0.6, 0.6, 0.85))):
            mask = res.details.get(key) if res.details else None
            if mask is not None:
                img[np.asarray(mask, bool)] = colour
        img[grid.occupied] = (0.1, 0.1, 0.1)
        ax.imshow(img, origin="lower", interpolation="nearest")
        if res.success:
            ax.plot(
                res.path[:, 1], res.path[:, 0], "-", color="#1f5fbf" if "astar" in label else "#2e9e44", lw=2
            )
        ax.plot(start[1], start[0], "o", color="#d62728")
        ax.plot(goal[1], goal[0], "*", color="#d62728", ms=12)
        name = RUN_TITLES.get(label, label)
        ax.set_title(
            f"{name}\n{res.length_m * 100:.1f} cm, {res.nodes_searched} cells searched"
            if res.success
            else f"{name}: no path",
            fontsize=9,
        )
        ax.set_xlabel("column (0.1 m cells)", fontsize=8)
        ax.set_ylabel("row", fontsize=8)
        ax.tick_params(labelsize=7)
    legend = [
        Patch(facecolor=(0.95, 0.55, 0.55), label="searched once"),
        Patch(facecolor=(0.55, 0.05, 0.05), label="searched most often"),
        Patch(facecolor=(0.6, 0.6, 0.85), label="virtual obstacle (eq. 7-8)"),
        Patch(facecolor=(0.55, 0.85, 0.55), label="switching area"),
        Patch(facecolor=(0.1, 0.1, 0.1), label="obstacle"),
    ]
    fig.legend(handles=legend, loc="lower center", ncol=5, fontsize=7, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return _png(fig)


def optimization_effects(summary: dict) -> bytes:
    """Figure 11 analogue: TNAPF's optimisation effect against Manhattan A* per obstacle ratio
    (time, length, nodes), means with 95 % intervals, the paper's figures as markers."""
    ratios = summary["ratios"]
    keys = (("time_pct", "search time"), ("length_pct", "path length"), ("nodes_pct", "nodes searched"))
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    width = 0.25
    x = np.arange(len(ratios))
    for k, (key, label) in enumerate(keys):
        means = [r["optimization_pct"][key]["mean"] for r in ratios]
        cis = [r["optimization_pct"][key]["ci"] for r in ratios]
        ax.bar(x + (k - 1) * width, means, width, yerr=cis, capsize=3, label=f"ours: {label}")
        paper = [r.get("paper", {}).get("optimization_pct", {}).get(key) for r in ratios]
        px = [xi + (k - 1) * width for xi, v in zip(x, paper, strict=True) if v is not None]
        pv = [v for v in paper if v is not None]
        if pv:
            ax.plot(px, pv, "k^", ms=6, label="paper" if k == 0 else None)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, [f"{r['ratio']:g}" for r in ratios])
    ax.set_xlabel("obstacle ratio")
    ax.set_ylabel("optimization effect of TNAPF vs A* (%)\n(positive: TNAPF lower)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig)


def mapping_result(grid: OccupancyGrid, truth: OccupancyGrid, estimate, odometry, truth_poses) -> bytes:
    """The built map beside the ground-truth raster, with the SLAM, odometry and true trajectories."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 5), dpi=110)
    for ax, g, title in ((axes[0], grid, "built map (gmapping-lite)"), (axes[1], truth, "ground truth")):
        _draw_map(ax, g)
        ax.plot(truth_poses[:, 0], truth_poses[:, 1], "-", color="#2ca02c", lw=1.5, label="true")
        ax.plot(estimate[:, 0], estimate[:, 1], "--", color="#1f5fbf", lw=1.5, label="SLAM (best particle)")
        ax.plot(odometry[:, 0], odometry[:, 1], ":", color="#d62728", lw=1.5, label="wheel odometry")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
    shades = [
        Patch(facecolor=(0.9, 0.9, 0.9), edgecolor="0.6", label="free"),
        Patch(facecolor=(0.05, 0.05, 0.05), label="occupied"),
        Patch(facecolor=(0.55, 0.55, 0.55), label="unknown"),
    ]
    handles, _ = axes[0].get_legend_handles_labels()
    axes[0].legend(handles=handles + shades, fontsize=7, loc="upper left")
    fig.tight_layout()
    return _png(fig)


def recorded_mapping(grid: OccupancyGrid, estimate, odometry, reference=None, title: str = "") -> bytes:
    """A map built from recorded data with the SLAM trajectory, raw odometry and, if the recording
    has one, its reference trajectory."""
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    _draw_map(ax, grid)
    if reference is not None:
        ax.plot(reference[:, 0], reference[:, 1], "-", color="#2ca02c", lw=1.2, label="reference")
    ax.plot(estimate[:, 0], estimate[:, 1], "--", color="#1f5fbf", lw=1.2, label="SLAM (best particle)")
    ax.plot(odometry[:, 0], odometry[:, 1], ":", color="#d62728", lw=1.2, label="odometry")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return _png(fig)


def fault_campaign(results: dict) -> bytes:
    """One panel per fault: each planner's success rate against the fault's severity, one line
    per world (solid) and the 90 % line the breaking severities are read against."""
    faults = results["faults"]
    n = max(1, len(faults))
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    styles = ("-", "--", ":", "-.")
    for ax, (fault, data) in zip(axes.flat, faults.items(), strict=False):
        for w, (world, planners) in enumerate(data["worlds"].items()):
            for planner, entry in planners.items():
                pts = entry["points"]
                ax.plot(
                    [p["severity"] for p in pts],
                    [100 * p["success_rate"] for p in pts],
                    styles[w % len(styles)],
                    marker="o",
                    ms=3,
                    color=COLOURS.get(planner),
                    label=f"{LABELS.get(planner, planner)}, {world}",
                )
        ax.axhline(100 * results["breaking_success_rate"], color="0.6", lw=0.8)
        ax.set_title(fault, fontsize=10)
        ax.set_xlabel("severity")
        ax.set_ylabel("goals reached (%)")
        ax.set_ylim(-5, 105)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(faults) :]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.04 + 0.025 * ((len(labels) + 3) // 4), 1, 1))
    return _png(fig)

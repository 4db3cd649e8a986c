"""Report figures, drawn off screen with matplotlib's Agg backend."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from tnapf_sim.grid.occupancy import OccupancyGrid
from tnapf_sim.viz._style import (
    COLOURS,
    FREE_RGB,
    INFLATION_RGBA,
    OCCUPIED_RGB,
    UNKNOWN_RGB,
    planner_label,
    plt,
    to_png,
)
from tnapf_sim.viz.campaign_figure import campaign_figure, fault_campaign  # noqa: F401 - the CLI's names


def _draw_map(ax, grid: OccupancyGrid, free_shade: float = 0.9) -> None:
    """The grid in world coordinates: unknown mid grey, free light grey, occupied black."""
    img = np.full(grid.shape + (3,), UNKNOWN_RGB[0])
    img[grid.free] = (free_shade, free_shade, free_shade)
    img[grid.occupied] = OCCUPIED_RGB
    ax.imshow(img, origin="lower", extent=_extent(grid), interpolation="nearest")


def _extent(grid: OccupancyGrid) -> tuple[float, float, float, float]:
    x0, y0 = grid.origin[0], grid.origin[1]
    return (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)


def paths_figure(
    grid: OccupancyGrid,
    costmap: OccupancyGrid,
    paths: dict[str, np.ndarray],
    trajectories: dict[str, np.ndarray],
    start: tuple[float, float],
    goal: tuple[float, float],
    title: str = "",
    options: dict[str, dict] | None = None,
) -> Figure:
    """The figure :func:`map_with_paths` saves (the caller closes it).

    Args:
        grid: the built map.
        costmap: the planning grid; its occupied cells beyond the map's obstacles are the inflation.
        paths: each planner's planned path, ``(n, 2)`` world points.
        trajectories: each planner's driven track, ``(n, 2)`` world points.
        start: the start, world ``(x, y)``.
        goal: the goal, world ``(x, y)``.
        title: the axes' title.
        options: each planner's options, for its name (see :func:`planner_label`).

    Returns:
        The figure, its legend outside the map.
    """
    # constrained layout makes room for a legend outside the axes, which tight_layout does not
    fig, ax = plt.subplots(figsize=(9.0, 6.4), dpi=120, layout="constrained")
    _draw_map(ax, grid, free_shade=FREE_RGB[0])
    inflated = np.zeros(costmap.shape + (4,))
    inflated[costmap.occupied] = INFLATION_RGBA
    ax.imshow(inflated, origin="lower", extent=_extent(costmap), interpolation="nearest")
    # The costmap's occupied cells include the obstacles themselves; drawn again on top, the
    # obstacles keep their own black instead of the tint's slate.
    walls = np.zeros(grid.shape + (4,))
    walls[grid.occupied] = (*OCCUPIED_RGB, 1.0)
    ax.imshow(walls, origin="lower", extent=_extent(grid), interpolation="nearest")
    for name, pts in paths.items():
        colour = COLOURS.get(name, None)
        label = planner_label(name, (options or {}).get(name))
        ax.plot(pts[:, 0], pts[:, 1], "-", lw=2.0, color=colour, label=f"{label} plan")
        track = trajectories.get(name)
        if track is not None and len(track):
            ax.plot(track[:, 0], track[:, 1], ":", lw=1.4, color=colour, label=f"{label} driven")
    ax.plot(*start, "o", color="#d62728", ms=8, label="start")
    ax.plot(*goal, "*", color="#d62728", ms=13, label="goal")
    shades = [
        Patch(facecolor=FREE_RGB, edgecolor="0.6", label="free"),
        Patch(facecolor=OCCUPIED_RGB, label="obstacle"),
        Patch(facecolor=UNKNOWN_RGB, label="unknown"),
        Patch(facecolor=INFLATION_RGBA, label="inflation (inscribed radius)"),
    ]
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=10)
    handles, _ = ax.get_legend_handles_labels()
    # outside the axes: inside, it covered the corner where the corridor's paths all turn
    ax.legend(handles=handles + shades, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)
    return fig


def map_with_paths(
    grid: OccupancyGrid,
    costmap: OccupancyGrid,
    paths: dict[str, np.ndarray],
    trajectories: dict[str, np.ndarray],
    start: tuple[float, float],
    goal: tuple[float, float],
    title: str = "",
    options: dict[str, dict] | None = None,
) -> bytes:
    """PNG bytes of the built map with the inflated obstacles, planned paths and driven tracks,
    laid out like the paper's Figure 16 (grey free space, black obstacles, tinted inflation).

    The arguments are :func:`paths_figure`'s.
    """
    return to_png(paths_figure(grid, costmap, paths, trajectories, start, goal, title, options))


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
    return to_png(fig)


#: Figure 11's bars: (summary key, label, the paper's key it is compared with or None). The
#: paper counts nodes as cost evaluations, repeats included; our "paper count" is the same count
#: and the only one its markers stand beside. Distinct cells have no paper figure.
EFFECT_BARS = (
    ("time_pct", "search time", "time_pct"),
    ("length_pct", "path length", "length_pct"),
    ("nodes_paper_pct", "nodes, paper count (evaluations)", "nodes_pct"),
    ("nodes_pct", "nodes, distinct cells", None),
)


def effects_figure(summary: dict) -> Figure:
    """The figure :func:`optimization_effects` saves (the caller closes it).

    Args:
        summary: :func:`tnapf_sim.experiments.table1.summarize`'s result.

    Returns:
        The figure: per obstacle ratio, a bar per :data:`EFFECT_BARS` entry and the paper's
        effect as a marker on the bar it is like for like with.
    """
    ratios = summary["ratios"]
    fig, ax = plt.subplots(figsize=(7.2, 4.2), dpi=110, layout="constrained")
    width = 0.8 / len(EFFECT_BARS)
    x = np.arange(len(ratios))
    marked = False
    for k, (key, label, paper_key) in enumerate(EFFECT_BARS):
        centres = x + (k - (len(EFFECT_BARS) - 1) / 2) * width
        effects = [r["optimization_pct"].get(key) or {} for r in ratios]
        ax.bar(
            centres,
            [e.get("mean", np.nan) for e in effects],
            width,
            yerr=[e.get("ci", 0.0) for e in effects],
            capsize=3,
            label=f"ours: {label}",
        )
        if paper_key is None:
            continue
        paper = [r.get("paper", {}).get("optimization_pct", {}).get(paper_key) for r in ratios]
        px = [c for c, v in zip(centres, paper, strict=True) if v is not None]
        pv = [v for v in paper if v is not None]
        if pv:
            ax.plot(px, pv, "k^", ms=6, label=None if marked else "paper (its Table 1 rows)")
            marked = True
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, [f"{r['ratio']:g}" for r in ratios])
    ax.set_xlabel("obstacle ratio")
    ax.set_ylabel("optimization effect of TNAPF vs A* (%)\n(positive: TNAPF lower)")
    ax.legend(fontsize=7)
    return fig


def optimization_effects(summary: dict) -> bytes:
    """Figure 11 analogue: TNAPF's optimisation effect against Manhattan A* per obstacle ratio
    (time, length, nodes in the paper's count and in distinct cells), means with 95 % intervals,
    the paper's figures as markers on the bars counted as the paper counts."""
    return to_png(effects_figure(summary))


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
    return to_png(fig)


def view_limits(
    grid: OccupancyGrid, tracks: list[np.ndarray | None], margin: float = 0.5
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The x and y limits that hold the grid's known cells and every track, plus ``margin``.

    Args:
        grid: the map; only its free and occupied cells count.
        tracks: ``(n, 2)`` world points each (None and empty ones are left out).
        margin: metres added on every side.

    Returns:
        ``((xmin, xmax), (ymin, ymax))`` in world metres; the whole grid when nothing is known
        and there is no track.
    """
    known = np.argwhere(grid.free | grid.occupied)
    x0, y0, res = grid.origin[0], grid.origin[1], grid.resolution
    lo, hi = [], []
    if len(known):
        (r0, c0), (r1, c1) = known.min(axis=0), known.max(axis=0)
        lo.append((x0 + c0 * res, y0 + r0 * res))
        hi.append((x0 + (c1 + 1) * res, y0 + (r1 + 1) * res))
    for track in tracks:
        if track is not None and len(track):
            pts = np.asarray(track, float)[:, :2]
            lo.append(pts.min(axis=0))
            hi.append(pts.max(axis=0))
    if not lo:
        e = _extent(grid)
        return (e[0], e[1]), (e[2], e[3])
    (xa, ya), (xb, yb) = np.min(lo, axis=0), np.max(hi, axis=0)
    return (float(xa - margin), float(xb + margin)), (float(ya - margin), float(yb + margin))


def recorded_mapping_figure(
    grid: OccupancyGrid, estimate, odometry, reference=None, title: str = ""
) -> Figure:
    """The figure :func:`recorded_mapping` saves (the caller closes it); its arguments are that
    function's. The view is cropped to :func:`view_limits`: a recording's grid is sized for any
    drive (28 x 28 m), and the mapped part filled a fifth of it."""
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110, layout="constrained")
    _draw_map(ax, grid)
    if reference is not None:
        ax.plot(reference[:, 0], reference[:, 1], "-", color="#2ca02c", lw=1.2, label="reference")
    ax.plot(estimate[:, 0], estimate[:, 1], "--", color="#1f5fbf", lw=1.2, label="SLAM (best particle)")
    ax.plot(odometry[:, 0], odometry[:, 1], ":", color="#d62728", lw=1.2, label="odometry")
    xlim, ylim = view_limits(grid, [estimate, odometry, reference])
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def recorded_mapping(grid: OccupancyGrid, estimate, odometry, reference=None, title: str = "") -> bytes:
    """A map built from recorded data with the SLAM trajectory, raw odometry and, if the recording
    has one, its reference trajectory, cropped to what was mapped and driven.

    Args:
        grid: the built map.
        estimate: the SLAM trajectory, ``(n, 2+)`` world points.
        odometry: the raw odometry trajectory, ``(n, 2+)``.
        reference: the recording's reference trajectory, if it has one.
        title: the axes' title.

    Returns:
        PNG bytes.
    """
    return to_png(recorded_mapping_figure(grid, estimate, odometry, reference, title))

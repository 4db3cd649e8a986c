"""The fault campaign's figure: each planner's success rate against each fault's severity."""

from __future__ import annotations

from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from tnapf_sim.viz._style import COLOURS, planner_label, plt, to_png

#: The x axis of each fault axis the shipped campaigns sweep (campaigns/*.yaml), with the unit
#: docs/faults.md gives its setting. The severity is not always the value set (a slip patch's is
#: 1 - traction, a box's its side), so the unit goes with the axis, not with the setting.
SEVERITY_AXES = {
    "lidar_dropout": ("beams dropped", "probability"),
    "lidar_noise": ("range noise", "x the RPLidar's"),
    "spurious_returns": ("false returns", "probability per beam"),
    "lidar_latency_s": ("scan latency", "s"),
    "lidar_yaw_offset_deg": ("lidar mounting yaw", "degrees"),
    "wheel_slip": ("slip patch, 1 - traction", "fraction"),
    "odometry_yaw_drift_deg_per_m": ("odometry yaw drift", "degrees per m"),
    "box_on_path": ("side of the box on the path", "m"),
    "box_on_planned_path": ("side of the box on the path", "m"),
    "doors_closed": ("doors closed", "count"),
    "only_route_closed": ("doors closed", "count"),
}
#: Units read off an axis name's ending when the axis is not one of the above, longest first.
SUFFIX_UNITS = (("_deg_per_m", "degrees per m"), ("_deg", "degrees"), ("_s", "s"), ("_m", "m"))
#: Each planner's line: the first drawn widest and hollow, so the ones drawn over it, where
#: their success rates coincide, leave it showing.
PLANNER_STYLES = (
    {"marker": "s", "ms": 8, "lw": 3.2, "mfc": "none", "mew": 1.6},
    {"marker": "o", "ms": 5, "lw": 1.8},
    {"marker": "^", "ms": 4, "lw": 0.9},
)
WORLD_STYLES = ("-", "--", ":", "-.")
#: Each planner is shifted sideways by this fraction of the axis's severity span, so markers at
#: the same severity and success rate stand side by side.
X_SHIFT = 0.015


def severity_axis(fault: str, data: dict | None = None) -> tuple[str, bool]:
    """The x-axis label of a fault axis and whether its ticks must be whole numbers.

    Args:
        fault: the fault axis's name in the campaign spec.
        data: its entry in the campaign results; a ``"severity_unit"`` key there overrides the
            unit looked up from the name, and whole-number severities get whole-number ticks.

    Returns:
        ``(label, integer_ticks)``, e.g. ``("doors closed (count)", True)``.
    """
    what, unit = SEVERITY_AXES.get(fault, (fault.replace("_", " "), None))
    if unit is None:
        unit = next((u for end, u in SUFFIX_UNITS if fault.endswith(end)), None)
    if data and data.get("severity_unit"):
        unit = data["severity_unit"]
    levels = (data or {}).get("severities") or []
    whole = bool(levels) and all(float(v).is_integer() for v in levels)
    label = f"{what} ({unit})" if unit else f"{what} (severity as the spec gives it)"
    return label, unit == "count" or whole


def campaign_figure(results: dict) -> Figure:
    """The figure :func:`fault_campaign` saves (the caller closes it).

    Args:
        results: :func:`tnapf_sim.experiments.campaign.campaign_results`' result.

    Returns:
        One panel per fault; see :func:`fault_campaign`.
    """
    faults = results["faults"]
    n = max(1, len(faults))
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.4 * rows), squeeze=False)
    for ax, (fault, data) in zip(axes.flat, faults.items(), strict=False):
        _campaign_panel(ax, fault, data, results["breaking_success_rate"])
    for ax in list(axes.flat)[len(faults) :]:
        ax.axis("off")
    legend: dict[str, object] = {}  # every planner and world of any panel, once
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    labels, handles = list(legend), list(legend.values())
    # a column of legend per column of panels: a single panel's three columns ran off the figure
    ncol = max(1, min(cols, len(labels)))
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=7, frameon=False)
    legend_in = 0.1 + 0.16 * -(-len(labels) // ncol)  # inches: a 7-point line is about 0.16
    fig.tight_layout(rect=(0, legend_in / fig.get_figheight(), 1, 1))
    return fig


def _campaign_panel(ax, fault: str, data: dict, breaking: float) -> None:
    levels = [p["severity"] for ws in data["worlds"].values() for e in ws.values() for p in e["points"]]
    span = (max(levels) - min(levels)) if levels else 0.0
    shift = X_SHIFT * (span or 1.0)
    planners = list(dict.fromkeys(name for ws in data["worlds"].values() for name in ws))
    for w, (world, entries) in enumerate(data["worlds"].items()):
        for k, planner in enumerate(planners):
            entry = entries.get(planner)
            if entry is None:
                continue
            pts = entry["points"]
            dx = (k - (len(planners) - 1) / 2) * shift
            ax.plot(
                [p["severity"] + dx for p in pts],
                [100 * p["success_rate"] for p in pts],
                WORLD_STYLES[w % len(WORLD_STYLES)],
                color=COLOURS.get(planner),
                label=f"{planner_label(planner)}, {world}",
                zorder=2 + k,
                **PLANNER_STYLES[k % len(PLANNER_STYLES)],
            )
    ax.axhline(100 * breaking, color="0.6", lw=0.8)
    label, whole = severity_axis(fault, data)
    if whole:
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_title(fault, fontsize=10)
    ax.set_xlabel(label, fontsize=9)
    ax.set_ylabel("goals reached (%)")
    ax.set_ylim(-5, 105)
    ax.grid(alpha=0.3)


def fault_campaign(results: dict) -> bytes:
    """One panel per fault: each planner's success rate against the fault's severity (in the
    axis's unit), one line style per world, one marker and width per planner, the planners
    shifted sideways a little so that coinciding ones stay visible, and the 90 % line the
    breaking severities are read against. PNG bytes."""
    return to_png(campaign_figure(results))

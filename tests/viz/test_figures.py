"""The report figures checked on the matplotlib objects their PNGs are saved from (issue 25):
what is plotted, where the legend sits, what colour the obstacles come out, the axes' limits,
labels and ticks."""

import numpy as np
import pytest
from matplotlib.container import BarContainer

from tnapf_sim.experiments.table1 import Table1Config, run_map, summarize
from tnapf_sim.experiments.table3 import ROW_OPTIONS
from tnapf_sim.grid.costmap import make_cost_grid
from tnapf_sim.grid.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from tnapf_sim.planning import plan
from tnapf_sim.viz._style import plt
from tnapf_sim.viz.campaign_figure import campaign_figure
from tnapf_sim.viz.figures import effects_figure, paths_figure, recorded_mapping_figure
from tnapf_sim.world import load_world, rasterize, resolve_world


@pytest.fixture
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def table1_summary():
    cfg = Table1Config(maps=3, repeats=1, workers=1)
    records = [run_map(cfg, i, m) for i in range(len(cfg.ratios)) for m in range(cfg.maps)]
    return summarize(cfg, records)


def _markers(ax):
    """Every paper marker's (x, y)."""
    return [tuple(p) for line in ax.get_lines() if line.get_marker() == "^" for p in line.get_xydata()]


def test_figure11_marks_the_paper_beside_our_count_of_the_same_thing(table1_summary, close_figures):
    ratios = table1_summary["ratios"]
    ax = effects_figure(table1_summary).axes[0]
    bars = {c.get_label(): c for c in ax.containers if isinstance(c, BarContainer)}
    count = bars["ours: nodes, paper count (evaluations)"]
    cells = bars["ours: nodes, distinct cells"]
    ours_count = [r["optimization_pct"]["nodes_paper_pct"]["mean"] for r in ratios]
    ours_cells = [r["optimization_pct"]["nodes_pct"]["mean"] for r in ratios]
    assert [b.get_height() for b in count] == pytest.approx(ours_count)
    assert [b.get_height() for b in cells] == pytest.approx(ours_cells)
    assert ours_count != pytest.approx(ours_cells)  # the two counts differ, so the test can tell
    marks = _markers(ax)
    for bar, entry in zip(count, ratios, strict=True):
        centre = bar.get_x() + bar.get_width() / 2
        # the paper's node effect (its Table 1's evaluation counts) stands on the paper-count bar
        assert (centre, entry["paper"]["optimization_pct"]["nodes_pct"]) in [
            (pytest.approx(x), pytest.approx(y)) for x, y in marks
        ]
    cell_centres = [b.get_x() + b.get_width() / 2 for b in cells]
    assert not any(np.isclose(x, c) for x, _ in marks for c in cell_centres)


@pytest.fixture(scope="module")
def corridor_scene():
    world = load_world(resolve_world("corridor"))
    grid = rasterize(world, 0.05, margin=0.5)
    cost = make_cost_grid(grid)
    costmap = cost.grid
    start = costmap.world_to_cell(world.start.x, world.start.y)
    goal = costmap.world_to_cell(world.goal.x, world.goal.y)
    paths = {
        name: costmap.cells_to_world(plan(cost, start, goal, planner=name, **ROW_OPTIONS.get(name, {})).path)
        for name in ("global_planner", "tnapf", "astar")
    }
    return world, grid, costmap, paths


def _draw_paths(scene, options=None):
    world, grid, costmap, paths = scene
    fig = paths_figure(
        grid, costmap, paths, {}, (world.start.x, world.start.y), (world.goal.x, world.goal.y), "t", options
    )
    fig.canvas.draw()
    return fig, fig.axes[0]


def test_paths_legend_leaves_every_path_point_in_view(corridor_scene, close_figures):
    fig, ax = _draw_paths(corridor_scene)
    legend = ax.get_legend().get_window_extent()
    for pts in corridor_scene[3].values():
        for x, y in ax.transData.transform(pts):
            assert not legend.contains(x, y)  # in the corridor they all turn near the upper left
    assert not legend.overlaps(ax.get_window_extent())


def test_paths_obstacles_come_out_in_their_legend_colour(corridor_scene, close_figures):
    fig, ax = _draw_paths(corridor_scene)
    grid = corridor_scene[1]
    occ = grid.occupied
    inner = occ[1:-1, 1:-1] & occ[:-2, 1:-1] & occ[2:, 1:-1] & occ[1:-1, :-2] & occ[1:-1, 2:]
    cells = np.argwhere(inner) + 1
    assert len(cells) > 20
    swatch = next(
        h
        for h, t in zip(ax.get_legend().legend_handles, ax.get_legend().get_texts(), strict=True)
        if t.get_text() == "obstacle"
    )
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    centres = grid.cells_to_world(cells[:: max(1, len(cells) // 40)])
    for x, y in ax.transData.transform(centres):
        pixel = image[int(image.shape[0] - y), int(x)]
        assert pixel == pytest.approx(swatch.get_facecolor()[:3], abs=2 / 255)


def test_paths_labels_are_the_table3_row_names(corridor_scene, close_figures):
    _, ax = _draw_paths(corridor_scene)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    plans = [label.removesuffix(" plan") for label in labels if label.endswith(" plan")]
    # the names the Table 3 text prints for these rows (tnapf_sim.experiments.table3.format_run)
    assert plans == ["A* (ROS global_planner)", "proposed (TNAPF)", "A* (octile, optimal)"]
    _, ax = _draw_paths(corridor_scene, {"astar": {"heuristic": "manhattan"}})
    assert "A* (manhattan) plan" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_recorded_mapping_is_cropped_to_the_known_cells_and_the_tracks(close_figures):
    cells = np.full((280, 280), UNKNOWN, np.uint8)  # 28 x 28 m, as a recording's grid
    cells[50:100, 30:90] = FREE  # y 5-10 m, x 3-9 m
    cells[50, 30:90] = OCCUPIED
    grid = OccupancyGrid(cells, 0.1, (0.0, 0.0, 0.0))
    estimate = np.array([[4.0, 6.0], [8.0, 9.0]])
    odometry = np.array([[4.0, 6.0], [9.5, 4.0]])  # drifted out of the mapped part
    ax = recorded_mapping_figure(grid, estimate, odometry).axes[0]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    held = (3.0, 9.5), (4.0, 10.0)  # known cells and tracks together
    for (lo, hi), (got_lo, got_hi) in zip(held, ((x0, x1), (y0, y1)), strict=True):
        assert lo - 1.0 <= got_lo <= lo and hi <= got_hi <= hi + 1.0
    assert (6.5 * 6.0) / ((x1 - x0) * (y1 - y0)) > 0.5  # what matters fills most of the view


def _points(levels, rates):
    pairs = zip(levels, rates, strict=True)
    return [{"severity": v, "success_rate": r, "runs": 5, "collisions": 0} for v, r in pairs]


def _campaign():
    planners = ("global_planner", "tnapf", "astar")
    axes = {
        "doors_closed": ([0, 1, 2], [1.0, 1.0, 0.0]),
        "lidar_latency_s": ([0.0, 0.2, 0.4, 0.8], [1.0, 1.0, 1.0, 0.4]),
        "lidar_dropout": ([0.0, 0.4, 0.8], [1.0, 1.0, 0.6]),
    }
    return {
        "breaking_success_rate": 0.9,
        "faults": {
            fault: {
                "severities": levels,
                # every planner with the same rates: the lines coincide
                "worlds": {
                    "corridor": {p: {"points": _points(levels, rates), "breaks_at": None} for p in planners}
                },
            }
            for fault, (levels, rates) in axes.items()
        },
    }


def test_campaign_shows_every_planner_where_their_rates_coincide(close_figures):
    fig = campaign_figure(_campaign())
    for ax in fig.axes[:3]:
        lines = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
        assert len(lines) == 3
        assert len({(line.get_marker(), line.get_linewidth()) for line in lines}) == 3
        spots = [set(map(tuple, ax.transData.transform(line.get_xydata()).round(1))) for line in lines]
        for i in range(3):
            for j in range(i + 1, 3):
                assert not spots[i] & spots[j]  # no marker drawn where another planner's is


def test_campaign_axes_name_their_unit_and_count_in_whole_numbers(close_figures):
    fig = campaign_figure(_campaign())
    fig.canvas.draw()
    by_title = {ax.get_title(): ax for ax in fig.axes}
    assert by_title["doors_closed"].get_xlabel() == "doors closed (count)"
    assert by_title["lidar_latency_s"].get_xlabel().endswith("(s)")
    assert by_title["lidar_dropout"].get_xlabel().endswith("(probability)")
    doors = by_title["doors_closed"]
    lo, hi = doors.get_xlim()
    ticks = [t for t in doors.get_xticks() if lo <= t <= hi]
    assert ticks and all(float(t).is_integer() for t in ticks)


def test_campaign_legend_fits_a_single_panel(close_figures):
    results = _campaign()
    results["faults"] = {"doors_closed": results["faults"]["doors_closed"]}
    fig = campaign_figure(results)
    fig.canvas.draw()
    box, page = fig.legends[0].get_window_extent(), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0
    assert not any(box.overlaps(ax.get_window_extent()) for ax in fig.axes)

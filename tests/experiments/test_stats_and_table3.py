"""The statistics behind every table, against scipy, and Table 3's summary over seeds."""

import math

import numpy as np
import pytest
from scipy import stats

from tnapf_sim.experiments.table3 import format_summary, optimization_pct, summarize_runs, without_wall_clock
from tnapf_sim.stats import mean_ci


def test_mean_ci_is_scipys_t_interval():
    x = np.array([3.1, 2.7, 3.9, 3.3, 2.8, 3.0])
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    got = mean_ci(x)
    assert got["mean"] == pytest.approx(x.mean()) and got["n"] == 6
    assert got["ci"] == pytest.approx((hi - lo) / 2)
    assert mean_ci([5.0]) == {"mean": 5.0, "ci": 0.0, "n": 1}
    empty = mean_ci([math.nan, math.inf])
    assert empty["n"] == 0 and math.isnan(empty["mean"])


def run(seed, tnapf_cm, base_cm, reached=True):
    def entry(cm, nodes):
        drive = {
            "reached_goal": reached, "collisions": 0, "final_position_error_m": 0.03,
            "mean_localization_error_m": 0.02, "max_localization_error_m": 0.04,
            "time_to_goal_s": 20.0, "min_clearance_m": 0.1,
        }  # fmt: skip
        return {"success": True, "path_length_cm": cm, "planning_time_s": 1e-4, "nodes_searched": nodes,
                "nodes_paper": 3 * nodes, "options": {}, "drive": drive}  # fmt: skip

    planners = {"global_planner": entry(base_cm, 900), "tnapf": entry(tnapf_cm, 80)}
    metrics = {"seed": seed, "planners": planners, "map": {"f1": 0.99, "ate_m": 0.02}}
    metrics["optimization_pct"] = optimization_pct(planners["global_planner"], planners["tnapf"])
    return metrics


def test_summary_over_seeds_counts_and_averages_what_the_runs_say():
    runs = [run(0, 700.0, 740.0), run(1, 710.0, 750.0, reached=False)]
    s = summarize_runs(runs)
    assert s["seeds"] == [0, 1]
    tn = s["planners"]["tnapf"]
    assert (tn["runs"], tn["planned"], tn["reached_goal"], tn["collisions"]) == (2, 2, 1, 0)
    assert tn["path_length_cm"]["mean"] == pytest.approx(705.0)
    assert tn["nodes_paper"]["mean"] == pytest.approx(240.0)
    length = s["optimization_pct"]["length"]
    assert length["mean"] == pytest.approx(np.mean([100 * 40 / 740, 100 * 40 / 750]))
    text = format_summary(s)
    assert "over 2 seeds (0..1)" in text and "1/2" in text and "proposed (TNAPF)" in text
    assert "length 5.37" in text


def test_wall_clock_figures_are_left_out_but_the_papers_constants_kept():
    metrics = {
        "planners": {"tnapf": {"planning_time_s": 1.0, "nodes_paper": 3}},
        "optimization_pct": {"time": 5.0, "length": 1.0},
        "paper": {"tnapf": {"planning_time_s": 6.0}},
    }
    assert without_wall_clock(metrics) == {
        "planners": {"tnapf": {"nodes_paper": 3}},
        "optimization_pct": {"length": 1.0},
        "paper": {"tnapf": {"planning_time_s": 6.0}},
    }


def test_one_sample_is_printed_as_one_sample_not_as_a_zero_interval():
    from tnapf_sim.stats import mean_pm

    assert mean_pm(mean_ci([2.0, 4.0]), ".1f") == f"3.0 +- {mean_ci([2.0, 4.0])['ci']:.1f}"
    assert mean_pm(mean_ci([2.5]), ".2f") == "2.50 (n=1)"
    assert mean_pm(mean_ci([]), ".2f") == mean_pm(None, ".2f") == "-"
    assert mean_pm(mean_ci([0.5, 0.7]), ".1f", sign="±", scale=100).startswith("60.0 ± ")


def test_the_printout_gives_the_smoothed_lengths_when_paths_were_smoothed():
    import copy
    import json
    from pathlib import Path

    from tnapf_sim.experiments.table3 import format_run

    golden = json.loads((Path(__file__).parents[1] / "golden" / "corridor_seed0.json").read_text())
    del golden["optimization_pct"]  # its time is wall clock, which the golden file leaves out
    assert "smoothing (cm, driven)" not in format_run(golden)  # raw paths: the table's own lengths
    smoothed = copy.deepcopy(golden)
    smoothed["smoothing"] = "shortcut"
    for name, length in (("global_planner", 650.04), ("tnapf", 640.0), ("astar", 633.33)):
        smoothed["planners"][name]["smoothed_length_cm"] = length
    line = next(x for x in format_run(smoothed).splitlines() if x.startswith("path length after"))
    assert line == (  # in the record's order of rows (the golden file's is sorted)
        "path length after shortcut smoothing (cm, driven): A* (octile, optimal) 633.3, "
        "A* (ROS global_planner) 650.0, proposed (TNAPF) 640.0"
    )


def test_the_printout_warns_when_the_map_does_not_fit_the_world():
    import copy
    import json
    from pathlib import Path

    from tnapf_sim.experiments.table3 import POOR_MAP_F1, format_run

    golden = json.loads((Path(__file__).parents[1] / "golden" / "corridor_seed0.json").read_text())
    del golden["optimization_pct"]
    assert golden["map"]["f1"] > 0.99 and "agrees poorly" not in format_run(golden)
    other = copy.deepcopy(golden)
    other["map"]["f1"] = 0.347  # another world's map, as run --map of a BARN map on the corridor
    assert 0.347 < POOR_MAP_F1
    warning = next(x for x in format_run(other).splitlines() if x.startswith("warning: the map"))
    assert warning == (
        "warning: the map agrees poorly with the world's ground truth (occupied F1 0.35): "
        "is it this world's map, with its origin?"
    )


def test_a_rotated_map_is_refused_naming_its_file_and_origin(tmp_path):
    import numpy as np
    import pytest

    from tnapf_sim.errors import InputFileError
    from tnapf_sim.experiments.navigation import prepare
    from tnapf_sim.experiments.run_config import RunConfig
    from tnapf_sim.grid.occupancy import OccupancyGrid
    from tnapf_sim.grid.rosmap import save_map

    save_map(OccupancyGrid(np.zeros((4, 4), np.uint8), 0.05, (-1.0, -1.0, 0.1)), tmp_path / "map.yaml")
    with pytest.raises(InputFileError, match=r"map.yaml: origin: the map's yaw is 0.1; .* unrotated map"):
        prepare(RunConfig(map=tmp_path / "map.yaml"))

"""The BARN-style study: BARN's challenge score on hand-worked cases and on the rows of a real
corridor run (the golden Table 3 run), the shipped 300-world spec as the sweep reads it, and
scripts/barn_study.py's reductions, difficulty cache and report."""

from __future__ import annotations

import csv
import json
from collections import Counter

import pytest
import yaml

from tests.conftest import ROOT, script
from tnapf_sim.control.limits import VelocityLimits
from tnapf_sim.experiments.barn import (
    LOWER_CLIP,
    UPPER_CLIP,
    barn_runs,
    barn_score,
    optimal_time,
    rank_bins,
    run_succeeded,
    study_max_speed,
)
from tnapf_sim.world.difficulty import METRIC_NAMES

SPEC = ROOT / "docs" / "studies" / "barn.yaml"


def _script():
    return script("barn_study")


# -- the score ---------------------------------------------------------------------------------------


def test_the_clip_is_the_current_evaluations():
    # BARN's evaluation script since February 2024: clip(AT, 2 OT, 8 OT), best score 1/2
    assert (LOWER_CLIP, UPPER_CLIP) == (2.0, 8.0)


@pytest.mark.parametrize(
    "success, actual, optimal, expected",
    [
        (True, 5.0, 10.0, 0.5),  # faster than 2 OT (impossible for a real robot): capped at 1/2
        (True, 20.0, 10.0, 0.5),  # exactly 2 OT
        (True, 40.0, 10.0, 0.25),  # between: OT / AT
        (True, 30.0, 12.0, 0.4),
        (True, 80.0, 10.0, 0.125),  # exactly 8 OT
        (True, 500.0, 10.0, 0.125),  # slower: floored at 1/8
        (False, 25.0, 10.0, 0.0),  # collided or timed out, whatever its time
        (False, None, 10.0, 0.0),
    ],
)
def test_barn_score_on_hand_worked_cases(success, actual, optimal, expected):
    assert barn_score(success, actual, optimal) == pytest.approx(expected, rel=1e-12)


def test_optimal_time_is_the_path_at_top_speed():
    assert optimal_time(7.0, 0.7) == pytest.approx(10.0)
    with pytest.raises(ValueError, match="path length"):
        optimal_time(0.0, 0.7)
    with pytest.raises(ValueError, match="top speed"):
        optimal_time(7.0, float("nan"))
    with pytest.raises(ValueError, match="needs its time to goal"):
        barn_score(True, None, 10.0)


def test_success_is_the_goal_reached_without_touching_anything():
    assert run_succeeded({"reached_goal": True, "collisions": 0})
    assert not run_succeeded({"reached_goal": True, "collisions": 2})
    assert not run_succeeded({"reached_goal": False, "collisions": 0})
    assert not run_succeeded({"reached_goal": False})  # a failed job's row


def test_the_top_speed_is_the_robots_in_the_studys_configuration():
    assert study_max_speed({}) == VelocityLimits().max_linear
    assert study_max_speed({"sim": {"robot": {"limits": {"max_linear": 0.45}}}}) == 0.45


def test_runs_join_rows_with_their_worlds_difficulty():
    metrics = {name: float(k) for k, name in enumerate(METRIC_NAMES)}
    difficulty = {"w": {**metrics, "path_length_m": 7.0}}
    base = {"world": "w", "seed": 0}
    rows = [
        {**base, "planner": "a", "reached_goal": True, "collisions": 0, "time_to_goal_s": 30.0},
        {**base, "planner": "b", "reached_goal": True, "collisions": 1, "time_to_goal_s": 15.0},
        {**base, "planner": "c", "reached_goal": False, "job_status": "failed"},
    ]
    a, b, c = barn_runs(rows, difficulty, 0.7)
    assert a["optimal_time_s"] == pytest.approx(10.0) and a["score"] == pytest.approx(1 / 3)
    assert (b["success"], b["score"]) == (False, 0.0)  # reached, but it touched something
    assert (c["success"], c["score"], c["drive_status"]) == (False, 0.0, "job failed")
    assert all(a[name] == metrics[name] for name in METRIC_NAMES)
    with pytest.raises(KeyError, match="'elsewhere' has no difficulty"):
        barn_runs([{**rows[0], "world": "elsewhere"}], difficulty, 0.7)


def test_the_score_of_a_real_corridor_runs_rows():
    """The golden corridor run (seed 0, every Table 3 planner; tests/nav/test_table3_golden.py
    keeps it current) as the sweep's rows, scored against the corridor's own shortest path."""
    from tnapf_sim.experiments.navigation import NAVIGATION, navigation_params
    from tnapf_sim.world import load_world, resolve_world
    from tnapf_sim.world.difficulty import world_difficulty

    golden = json.loads((ROOT / "tests" / "golden" / "corridor_seed0.json").read_text())
    params = navigation_params("corridor", 0, list(golden["planners"]), {}, {})
    rows = NAVIGATION.rows(params, {"metrics": golden})
    difficulty = world_difficulty(load_world(resolve_world("corridor")))
    runs = barn_runs(rows, {"corridor": difficulty.as_dict()}, study_max_speed({}))
    assert [r["planner"] for r in runs] == list(golden["planners"])
    ot = difficulty.path_length_m / VelocityLimits().max_linear
    for run, row in zip(runs, rows, strict=True):
        assert run["success"] and row["collisions"] == 0
        assert run["time_to_goal_s"] == row["time_to_goal_s"] < UPPER_CLIP * ot
        assert run["optimal_time_s"] == pytest.approx(ot)
        assert run["score"] == pytest.approx(min(1 / LOWER_CLIP, ot / row["time_to_goal_s"]))


@pytest.mark.parametrize(
    "values, bins, expected",
    [
        ({"a": 3.0, "b": 1.0, "c": 2.0, "d": 4.0}, 4, {"b": 0, "c": 1, "a": 2, "d": 3}),
        ({"a": 3.0, "b": 1.0, "c": 2.0, "d": 4.0, "e": 5.0}, 2, {"b": 0, "c": 0, "a": 0, "d": 1, "e": 1}),
        ({"y": 1.0, "x": 1.0, "z": 0.5}, 3, {"z": 0, "x": 1, "y": 2}),  # ties by name
    ],
)
def test_rank_bins_split_worlds_by_rank(values, bins, expected):
    assert rank_bins(values, bins) == expected


# -- the spec --------------------------------------------------------------------------------------


def test_the_shipped_spec_is_300_distinct_worlds_of_the_six_admissible_sets(monkeypatch):
    from tnapf_sim.experiments import spec as spec_module
    from tnapf_sim.world.generate import parse_name

    # the sweep's own loader, without drawing and checking 300 worlds (minutes)
    monkeypatch.setattr(spec_module, "_check_navigation", lambda *args: None)
    spec = spec_module.load_spec(SPEC)
    worlds = [j.params["world"] for j in spec.jobs]
    assert len(worlds) == len(set(worlds)) == 300
    assert {tuple(j.params["planners"]) for j in spec.jobs} == {("global_planner", "tnapf", "astar")}
    names = [parse_name(w) for w in worlds]
    assert {n.family for n in names} == {"barn"}
    assert sorted(n.seed for n in names) == list(range(300))  # every set seeds of its own
    sets = Counter((n.values["fill"], n.values["smooth_iter"]) for n in names)
    assert sets == {(fill, rounds): 50 for fill in (0.15, 0.2) for rounds in (2, 3, 4)}


# -- the script ------------------------------------------------------------------------------------


def test_the_scripts_reductions():
    script = _script()
    whole = script.reduced_spec(SPEC, None, None, None)
    assert whole == yaml.safe_load(SPEC.read_text())  # the whole study runs the spec as it is
    one_each = script.reduced_spec(SPEC, None, 1, None)["worlds"]
    assert one_each == [
        "barn:0?fill=0.15&smooth_iter=2", "barn:50?fill=0.15&smooth_iter=3", "barn:100?fill=0.15",
        "barn:150?smooth_iter=2", "barn:200?smooth_iter=3", "barn:250",
    ]  # fmt: skip
    assert script.reduced_spec(SPEC, [5, 2], None, 3)["worlds"] == [
        "barn:200?smooth_iter=3", "barn:201?smooth_iter=3", "barn:202?smooth_iter=3",
    ]  # fmt: skip
    assert script.reduced_spec(SPEC, None, 2, 3)["worlds"][2] == "barn:50?fill=0.15&smooth_iter=3"
    with pytest.raises(SystemExit, match="--sets: 7 is not one of the spec's sets"):
        script.reduced_spec(SPEC, [7], None, None)


def test_the_difficulty_cache_measures_each_world_once(tmp_path, monkeypatch):
    import tnapf_sim.world.difficulty as difficulty

    script = _script()
    measured = []
    real = difficulty.world_difficulty

    def counting(world, *args, **kwargs):
        measured.append(world.name)
        return real(world, *args, **kwargs)

    monkeypatch.setattr(difficulty, "world_difficulty", counting)
    first = script.difficulties(tmp_path, ["u_trap", "office", "u_trap"])
    again = script.difficulties(tmp_path, ["office", "u_trap"])
    assert measured == ["u_trap", "office"] and again == first
    with (tmp_path / "difficulty.csv").open() as fh:
        assert [r["world"] for r in csv.DictReader(fh)] == ["u_trap", "office"]


def _load(name):
    from tnapf_sim.world import load_world, resolve_world

    return load_world(resolve_world(name))


def test_the_report_writes_runs_table_and_figure(tmp_path, capsys, monkeypatch):
    import tnapf_sim.viz.barn_figure as figure
    from tnapf_sim.sweep.store import parquet_bytes

    script = _script()
    drawn = []  # the figure itself is tested in tests/viz/test_barn_figure.py
    monkeypatch.setattr(figure, "save_barn_figure", lambda runs, path: drawn.append((len(runs), path)))
    rows = [
        {"world": "u_trap", "seed": 0, "planner": "tnapf", "reached_goal": True, "collisions": 0,
         "time_to_goal_s": 12.5, "drive_status": "reached", "job_status": "done"},
        {"world": "u_trap", "seed": 0, "planner": "astar", "reached_goal": False, "collisions": 0,
         "time_to_goal_s": None, "drive_status": "timeout", "job_status": "done"},
    ]  # fmt: skip
    (tmp_path / "results.parquet").write_bytes(parquet_bytes(rows))
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump({"experiment": "navigation", "config": {}}))
    script.report(tmp_path)
    with (tmp_path / "barn_runs.csv").open() as fh:
        runs = list(csv.DictReader(fh))
    ot = _d("u_trap")["path_length_m"] / VelocityLimits().max_linear
    assert [r["planner"] for r in runs] == ["tnapf", "astar"]
    assert float(runs[0]["score"]) == pytest.approx(min(0.5, max(0.125, ot / 12.5)), rel=1e-6)
    assert float(runs[1]["score"]) == 0.0 and runs[1]["drive_status"] == "timeout"
    assert drawn == [(2, tmp_path / "barn.png")]
    assert "| tnapf | 1 | 1 | 100 % |" in (tmp_path / "barn.md").read_text()
    assert "| astar | 1 | 0 | 0 % | 0.000 | - |" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="no results.parquet"):
        script.report(tmp_path / "elsewhere")


def _d(name):
    from tnapf_sim.world.difficulty import world_difficulty

    return world_difficulty(_load(name)).as_dict()

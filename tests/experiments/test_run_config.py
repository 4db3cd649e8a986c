"""One configuration tree for a run: strict from YAML, written whole into metrics.json, and a run
repeated from its own metrics.json gives the same metrics (timings apart)."""

import json

import pytest

from tnapf_sim.config_tree import ConfigError, build, to_data
from tnapf_sim.experiments.run_config import RunConfig, load_run_config
from tnapf_sim.experiments.table3 import without_wall_clock


def test_the_tree_goes_to_data_and_back_unchanged():
    cfg = RunConfig()
    data = json.loads(json.dumps(to_data(cfg)))
    assert build(RunConfig, data) == cfg
    assert set(data) == {
        "world",
        "seed",
        "seeds",
        "planners",
        "planner_options",
        "map",
        "navigation",
        "sim",
        "slam",
        "faults",
    }
    costmap = data["navigation"]["costmap"]
    assert costmap["footprint_padding"] == 0.074 and costmap["inflation_radius"] == 0.55
    assert data["sim"]["robot"]["base_radius"] == 0.176


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "navigation: {costmap: {inflation_radus: 0.3}}",
            "config.navigation.costmap.inflation_radus: unknown key",
        ),
        ("navigation: {costmap: {inflation_radus: 0.3}}", "did you mean 'inflation_radius'?"),
        ("navigation: {controller_plugin: 3}", "config.navigation.controller_plugin: expected text, got 3"),
        (
            "navigation: {max_recoveries: 2}",
            "max_recoveries: this setting is now config.navigation.behaviors.number_of_retries",
        ),
        ("navigation: {costmap: {plugins: [inflation_layer, static_layer]}}", "must begin with static_layer"),
        ("sim: {lidar: {beams: 3.5}}", "config.sim.lidar.beams: expected an integer, got 3.5"),
        ("seeds: 0", "config: seeds must be at least 1, got 0"),
        (
            "navigation: {smoothing: spline}",
            "config.navigation: navigation.smoothing must be one of none, shortcut",
        ),
        ("slam: 3", "config.slam: expected a mapping of settings, got 3"),
    ],
)
def test_bad_settings_name_the_file_and_the_key_path(tmp_path, text, message):
    path = tmp_path / "run.yaml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError) as err:
        load_run_config(path)
    assert str(err.value).startswith(f"{path}: ") and message in str(err.value)


def test_a_run_repeated_from_its_own_metrics_gives_the_same_metrics(tmp_path, tnapf_sim_cli):
    # in one process, the repeat takes the map the first run built only if its configuration
    # came back whole (the map is kept by everything that shapes the mapping drive)
    first, again = tmp_path / "a", tmp_path / "b"
    done = tnapf_sim_cli(
        "run", "--planners", "astar", "--seed", "3", "--planner-option", "astar.heuristic=octile",
        "--footprint-padding", "0.084", "--out", first,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    metrics = json.loads((first / "metrics.json").read_text())
    assert (
        metrics["config"]["seed"] == 3
        and metrics["config"]["navigation"]["costmap"]["footprint_padding"] == 0.084
    )
    assert metrics["config"]["planner_options"] == {"astar": {"heuristic": "octile"}}
    done = tnapf_sim_cli("run", "--config", first / "metrics.json", "--out", again)
    assert done.returncode == 0, done.stderr
    assert "the map this process built before" in done.stdout + done.stderr
    repeat = json.loads((again / "metrics.json").read_text())
    assert without_wall_clock(repeat) == without_wall_clock(metrics)


def test_a_tree_with_every_kind_of_fault_goes_to_data_and_back_unchanged():
    faults = {
        "lidar": {"dropout": 0.2, "noise_scale": 2.0, "spurious_rate": 0.01, "latency_s": 0.1},
        "wheels": {"slip_patches": [{"center": [2.0, 0.8], "radius": 0.4, "traction": 0.5}]},
        "odometry": {"scale_error": 0.01, "yaw_drift_deg_per_m": 1.0},
        "events": [
            {"at_s": 4.0, "add_box": {"on_path": 0.5, "size": [0.4, 0.4], "name": "b"}},
            {"at_s": 5.0, "remove": "b"},
            {"at_s": 6.0, "close": "door_west"},
            {"at_s": 8.0, "kidnap": {"x": 4.3, "y": 1.0}},
        ],
    }
    cfg = build(RunConfig, {"faults": faults})
    assert [e.action for e in cfg.faults.events] == ["add_box", "remove", "close", "kidnap"]
    data = json.loads(json.dumps(to_data(cfg)))
    assert build(RunConfig, data) == cfg


def test_a_config_files_own_paths_are_read_from_its_folder(tmp_path, monkeypatch):
    folder = tmp_path / "cfg"
    folder.mkdir()
    (folder / "map.yaml").write_text("image: map.pgm\n")
    (folder / "route.yaml").write_text("name: route\n")
    (folder / "run.yaml").write_text("world: route.yaml\nmap: map.yaml\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    cfg = load_run_config(folder / "run.yaml")
    assert (cfg.world, cfg.map) == (str(folder / "route.yaml"), str(folder / "map.yaml"))
    # names and generated worlds are no files
    (folder / "named.yaml").write_text("world: 'rooms:7?door_width=1.0'\n")
    assert load_run_config(folder / "named.yaml").world == "rooms:7?door_width=1.0"
    (folder / "shipped.yaml").write_text("world: maze\n")
    assert load_run_config(folder / "shipped.yaml").world == "maze"


def test_a_record_of_paths_relative_to_where_its_run_started_still_repeats_there(tmp_path, monkeypatch):
    # metrics.json of runs before paths were recorded whole: out/run/map.yaml from the start folder
    (tmp_path / "out" / "run").mkdir(parents=True)
    (tmp_path / "out" / "run" / "map.yaml").write_text("image: map.pgm\n")
    record = tmp_path / "out" / "again"
    record.mkdir()
    (record / "metrics.json").write_text(json.dumps({"config": {"map": "out/run/map.yaml"}, "planners": {}}))
    monkeypatch.chdir(tmp_path)
    assert load_run_config(record / "metrics.json").map == "out/run/map.yaml"


def test_files_named_on_the_command_line_are_recorded_whole(tmp_path, monkeypatch):
    from tnapf_sim.cli.run import build_parser, run_config

    monkeypatch.chdir(tmp_path)
    args = build_parser().parse_args(["--world", "worlds/w.yaml", "--map", "out/map.yaml"])
    cfg = run_config(args)
    assert (cfg.world, cfg.map) == (str(tmp_path / "worlds" / "w.yaml"), str(tmp_path / "out" / "map.yaml"))
    assert run_config(build_parser().parse_args(["--world", "barn:3"])).world == "barn:3"


def test_only_options_that_change_a_row_are_reported_as_changed_from_the_papers():
    from tnapf_sim.experiments.navigation import changed_options

    # the paper's own values, as given or as the planner reads them, are no change
    assert changed_options("tnapf", {"heuristic": "manhattan", "switch_margin": 1}) == {}
    assert changed_options("astar", {"heuristic": "octile"}) == {}  # the row's own (ROW_OPTIONS)
    assert changed_options("tnapf", {"heuristic": "octile", "switch_margin": 1}) == {"heuristic": "octile"}
    assert changed_options("astar", {"heuristic": "manhattan"}) == {"heuristic": "manhattan"}

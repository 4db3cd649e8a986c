"""Faults from the command line: run --faults / --fault, and tnapf-sim campaign, each through
``tnapf_sim.cli.main`` in this process."""

from __future__ import annotations

import json
import textwrap

import pytest

from tnapf_sim.atomic import write_files
from tnapf_sim.experiments.table3 import without_wall_clock
from tnapf_sim.grid.rosmap import map_files
from tnapf_sim.world import load_world, rasterize, resolve_world

BOTH_DOORS = """\
faults:
  events:
    - {at_s: 1.0, close: door_west}
    - {at_s: 1.0, close: door_south}
"""


@pytest.fixture
def cli(tnapf_sim_cli):
    return tnapf_sim_cli


@pytest.fixture(scope="module")
def truth_map(tmp_path_factory):
    """The corridor's ground truth as a ROS map, so that no command here has to map."""
    path = tmp_path_factory.mktemp("map") / "corridor.yaml"
    write_files(map_files(rasterize(load_world(resolve_world("corridor")), 0.05), path))
    return path


@pytest.mark.slow
def test_run_with_a_faults_file_records_them_and_its_metrics_repeat_the_run(cli, tmp_path, truth_map):
    faults = tmp_path / "doors.yaml"
    faults.write_text(BOTH_DOORS)
    out = tmp_path / "run"
    done = cli("run", "--faults", faults, "--map", truth_map, "--planners", "astar", "--out", out)
    assert done.returncode == 1, done.stderr  # the drive did not reach its goal
    assert "no (goal_unreachable)" in done.stdout and "door door_west closes" in done.stdout
    metrics = json.loads((out / "metrics.json").read_text())
    drive = metrics["planners"]["astar"]["drive"]
    assert drive["status"] == "goal_unreachable" and drive["end_time_s"] < 60.0
    assert [e["event"] for e in drive["fault_events"]] == ["door door_west closes", "door door_south closes"]
    assert metrics["config"]["faults"]["events"][1]["close"] == "door_south"
    again = cli("run", "--config", out / "metrics.json", "--out", tmp_path / "again")
    assert again.returncode == 1, again.stderr
    repeated = json.loads((tmp_path / "again" / "metrics.json").read_text())
    assert without_wall_clock(repeated["planners"]) == without_wall_clock(metrics["planners"])


@pytest.mark.slow
def test_a_fault_setting_on_the_command_line_is_applied(cli, tmp_path, truth_map):
    out = tmp_path / "run"
    done = cli(
        "run", "--map", truth_map, "--planners", "astar", "--out", out,
        "--fault", "events=[{at_s: 2.0, add_box: {on_path: 0.5, size: [0.4, 0.4]}}]",
        "--fault", "lidar.dropout=0.2",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["config"]["faults"]["lidar"]["dropout"] == 0.2
    drive = metrics["planners"]["astar"]["drive"]
    assert drive["reached_goal"] and drive["replans"] >= 1 and drive["collisions"] == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--fault", "lidar.dropot=0.2"], "run: error: --fault: faults.lidar.dropot: unknown key"),
        (["--fault", "lidar.dropout=1.5"], "lidar.dropout must be a number in [0, 1], got 1.5"),
        (
            ["--fault", "events=[{at_s: 1, close: door_x}]"],
            "faults.events[0].close: corridor has no door 'door_x'",
        ),
        (["--fault", "noequals"], "argument --fault: expected KEY=VALUE"),
        (
            ["--faults", "FILE:faults: {whels: {}}"],
            "faults.whels: unknown key (valid: lidar, wheels, odometry, events)",
        ),
        (["--faults", "FILE:lidar: {dropout: 0.1}"], "one top-level key 'faults:', found keys lidar"),
        (["--faults", "FILE:faults: [1"], "not valid YAML"),
    ],
)
def test_bad_faults_are_one_line_with_exit_2_and_nothing_written(cli, tmp_path, args, message):
    if args[1].startswith("FILE:"):
        path = tmp_path / "faults.yaml"
        path.write_text(args[1][5:])
        args = [args[0], str(path)]
    out = tmp_path / "run"
    done = cli("run", *args, "--out", out)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()  # argparse's own errors come after its usage lines
    assert message in lines[-1] and sum("error:" in line for line in lines) == 1
    assert not out.exists()


@pytest.mark.slow
def test_a_campaign_writes_success_against_severity_and_where_each_planner_breaks(cli, tmp_path, truth_map):
    spec = tmp_path / "doors.yaml"
    spec.write_text(
        textwrap.dedent(f"""\
        experiment: campaign
        worlds: [corridor]
        planners: [astar]
        seeds: {{count: 1}}
        config: {{map: {truth_map}, navigation: {{planning_repeats: 1}}}}
        faults:
          doors_closed:
            set: events
            values: [[], [{{at_s: 1.0, close: door_west}}, {{at_s: 1.0, close: door_south}}]]
            severity: [0, 2]
        """)
    )
    out = tmp_path / "campaign"
    done = cli("campaign", spec, "--out", out, "--workers", "1")
    assert done.returncode == 0, done.stderr
    results = json.loads((out / "campaign.json").read_text())
    entry = results["faults"]["doors_closed"]["worlds"]["corridor"]["astar"]
    assert [p["success_rate"] for p in entry["points"]] == [1.0, 0.0]
    assert entry["points"][1]["statuses"] == {"goal_unreachable": 1}
    assert entry["breaks_at"] == 2 and results["jobs"]["done"] == 2
    assert (out / "campaign.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "below 90 % from: 2" in done.stdout
    again = cli("campaign", spec, "--out", out, "--workers", "1")
    assert again.returncode == 0 and "skipped 2 job(s)" in again.stderr + again.stdout
    assert json.loads((out / "campaign.json").read_text())["faults"] == results["faults"]


def test_the_shipped_campaigns_parse_and_cover_every_fault_kind():
    from tnapf_sim.cli.campaign import load_campaign

    spec = load_campaign(None, None, None, None)
    axes = set(spec.axes)
    assert {"lidar_dropout", "lidar_noise", "wheel_slip", "box_on_path", "doors_closed"} <= axes
    assert all(
        j.params["world"] == "corridor" for j in spec.jobs if j.params["campaign"]["fault"] == "doors_closed"
    )
    floors = load_campaign(
        resolve_world("corridor").parent.parent / "campaigns" / "corridor_floors.yaml", None, None, None
    )
    assert len(floors.jobs) == 3 * 20
    narrowed = load_campaign(None, 1, ["maze"], ["lidar_dropout"])
    assert {j.params["world"] for j in narrowed.jobs} == {"maze"} and len(narrowed.jobs) == 6

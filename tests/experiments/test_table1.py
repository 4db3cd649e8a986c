import json
import re
import subprocess
import sys

import pytest

from tnapf_sim.cli.table1 import main
from tnapf_sim.experiments.table1 import Table1Config, run_table1, summarize


def strip_timing(obj):
    if isinstance(obj, dict):
        return {k: strip_timing(v) for k, v in obj.items() if not re.search("time", k)}
    if isinstance(obj, list):
        return [strip_timing(v) for v in obj]
    return obj


def test_same_seed_same_table_but_timings(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["--maps", "12", "--seed", "7", "--out", str(a), "--repeats", "1", "--workers", "2"]) == 0
    assert main(["--maps", "12", "--seed", "7", "--out", str(b), "--repeats", "1", "--workers", "1"]) == 0
    ja = json.loads((a / "table1.json").read_text())
    jb = json.loads((b / "table1.json").read_text())
    assert strip_timing({**ja, "config": {}}) == strip_timing({**jb, "config": {}})
    rows = (a / "table1.csv").read_text().splitlines()
    assert len(rows) == 1 + 12 * 3 * 4
    other = tmp_path / "c"
    main(["--maps", "12", "--seed", "8", "--out", str(other), "--repeats", "1"])
    assert strip_timing(json.loads((other / "table1.json").read_text())) != strip_timing(ja)


def test_summary_holds_the_papers_columns_and_the_gap_to_optimum():
    cfg = Table1Config(maps=8, seed=1, repeats=1, workers=1)
    records = run_table1(cfg)
    assert [r["obstacles"] for r in records] == [60] * 8 + [100] * 8 + [140] * 8
    s = summarize(cfg, records)
    for entry in s["ratios"]:
        assert set(entry["optimization_pct"]) == {"time_pct", "length_pct", "nodes_pct", "nodes_paper_pct"}
        assert 0.0 <= entry["tnapf_shorter_by_paper_min_pct"] <= entry["tnapf_shorter_than_astar_pct"]
        assert entry["planners"]["tnapf"]["gap_to_optimal_pct"]["mean"] >= 0.0
    for r in records:
        # the paper's count for its A*: 8 per expansion whose neighbours were costed (the goal's
        # never are), so a multiple of 8 as every A* count in the paper's Table 1
        a = r["astar_manhattan"]
        assert a["nodes_paper"] == 8 * (a["nodes_expanded"] - 1)
        t = r["tnapf"]
        assert t["straight_steps"] + 2 * t["diagonal_steps"] >= 38  # 19 + 19 cells to cross
        assert t["monotone"] == (t["straight_steps"] + 2 * t["diagonal_steps"] == 38)
    # the paper's (a) map: 303.85 cm -> 292.12 cm is a 3.86 % shortening
    p015 = s["ratios"][0]["paper"]
    assert abs(p015["optimization_pct"]["length_pct"] - (3.86 + 5.79) / 2) < 0.01


def test_bad_arguments_exit_non_zero_with_one_line(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.table1", "--maps", "0", "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "--maps must be >= 1" in proc.stderr
    assert not (tmp_path / "x").exists()
    proc = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.table1", "--generator", "blobs", "--out", str(tmp_path / "y")],
        capture_output=True,
        text=True,
    )
    assert (
        proc.returncode == 2 and "invalid choice: 'blobs' (choose from 'clustered', 'uniform')" in proc.stderr
    )


def test_unwritable_output_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "tnapf_sim.table1",
            "--maps",
            "1",
            "--repeats",
            "1",
            "--out",
            str(blocker / "out"),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and f"--out {blocker / 'out'}: {blocker} is not a folder" in proc.stderr


def test_a_tnapf_option_reaches_every_tnapf_run_and_the_record(tmp_path, capsys):
    from tnapf_sim.experiments.table1 import make_map
    from tnapf_sim.planning import plan

    out = tmp_path / "oct"
    args = ["--maps", "3", "--seed", "2", "--out", str(out), "--repeats", "1", "--workers", "1"]
    assert main([*args, "--tnapf-option", "heuristic=octile", "--tnapf-option", "region_radius=4"]) == 0
    summary = json.loads((out / "table1.json").read_text())
    assert summary["config"]["tnapf_options"] == {"heuristic": "octile", "region_radius": 4}
    cfg = Table1Config(maps=3, seed=2, repeats=1, workers=1)
    rows = [line.split(",") for line in (out / "table1.csv").read_text().splitlines()]
    header, body = rows[0], rows[1:]
    tnapf = [dict(zip(header, r, strict=True)) for r in body if "tnapf" in r]
    expected = []
    for i in range(len(cfg.ratios)):
        for j in range(cfg.maps):
            grid, start, goal, _ = make_map(cfg, i, j)
            r = plan(grid, start, goal, planner="tnapf", heuristic="octile", region_radius=4)
            expected.append(r.nodes_searched)
    assert [int(r["nodes_searched"]) for r in tnapf] == expected
    assert main([*args, "--tnapf-option", "heuristik=octile"]) == 2
    assert "did you mean 'heuristic'" in capsys.readouterr().err


# The paper's Table 1 claims, on 200 clustered maps per ratio (seed 0). Measured with
# `python -m tnapf_sim.table1 --maps 1000 --seed 0`: TNAPF 4.9 / 8.3 / 9.1 % longer than the
# Manhattan A*, 54.6 / 9.8 / -4.3 % fewer nodes in the paper's count, 59 / 44 / 38 % fewer cells.
@pytest.fixture(scope="module")
def table1_200():
    cfg = Table1Config(maps=200, seed=0, repeats=1, workers=1)
    return summarize(cfg, run_table1(cfg))


def test_tnapf_searches_fewer_cells_than_the_papers_astar_at_every_ratio(table1_200):
    for entry in table1_200["ratios"]:
        assert entry["optimization_pct"]["nodes_pct"]["mean"] > 25.0, entry["ratio"]


@pytest.mark.xfail(strict=True, reason="not reproduced: TNAPF is 4.9-9.1 % longer than the paper's A*")
def test_paper_claim_tnapf_shorter_than_the_papers_astar(table1_200):
    for entry in table1_200["ratios"]:
        assert entry["optimization_pct"]["length_pct"]["mean"] > 0.0, entry["ratio"]


@pytest.mark.xfail(
    strict=True, reason="not reproduced: 54.6 / 9.8 / -4.3 % fewer nodes in the paper's count, not 87-91 %"
)
def test_paper_claim_nodes_reduced_by_more_than_85_pct_in_the_papers_count(table1_200):
    for entry in table1_200["ratios"]:
        assert entry["optimization_pct"]["nodes_paper_pct"]["mean"] > 85.0, entry["ratio"]


def test_more_planners_run_beside_the_four_and_optimal_ones_match_the_optimum(tmp_path):
    cfg = Table1Config(maps=20, seed=4, repeats=1, workers=1, planners=("jps", "theta_star", "apf"))
    records = run_table1(cfg)
    for rec in records:
        assert rec["jps"]["length_cm"] == pytest.approx(rec["astar_octile"]["length_cm"], abs=1e-6)
        assert rec["theta_star"]["length_cm"] <= rec["astar_octile"]["length_cm"] + 1e-6
    summary = summarize(cfg, records)
    for entry in summary["ratios"]:
        assert entry["planners"]["jps"]["gap_to_optimal_pct"]["mean"] == pytest.approx(0.0, abs=1e-9)
        assert entry["planners"]["apf"]["success_rate"] < 1.0  # the classic field stalls on clutter
    with pytest.raises(ValueError, match=r"unknown planner .jsp.; registered: .*did you mean .jps.\?"):
        Table1Config(planners=("jsp",))

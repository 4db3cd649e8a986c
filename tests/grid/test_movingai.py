import pytest

from tnapf_sim.errors import InputFileError
from tnapf_sim.grid.movingai import read_map, read_scen
from tnapf_sim.planning import plan
from tnapf_sim.planning.validate import path_problem

FILES = [("arena", 49, 49), ("den312d", 81, 65), ("Boston_0_256", 256, 256)]


@pytest.mark.parametrize("name, height, width", FILES)
def test_optimal_astar_reproduces_every_sampled_optimum(movingai_dir, name, height, width):
    grid = read_map(movingai_dir / f"{name}.map")
    assert grid.shape == (height, width)
    scen = read_scen(movingai_dir / f"{name}.map.scen")
    sample = scen[:: max(1, len(scen) // 60)]
    for s in sample:
        r = plan(grid, s.start, s.goal, planner="astar", heuristic="octile")
        assert r.success
        assert r.length_cells == pytest.approx(s.optimal_length, abs=1e-6), s
        tn = plan(grid, s.start, s.goal, planner="tnapf")
        assert tn.success and path_problem(grid.blocked(), tn.path, s.start, s.goal) is None
        assert tn.length_cells >= s.optimal_length - 1e-6
        jp = plan(grid, s.start, s.goal, planner="jps")
        assert jp.length_cells == pytest.approx(s.optimal_length, abs=1e-6), s
        assert path_problem(grid.blocked(), jp.path, s.start, s.goal) is None


@pytest.mark.parametrize("name", [name for name, _, _ in FILES])
def test_jump_point_search_reproduces_every_optimum_of_the_file(movingai_dir, name):
    from tnapf_sim.experiments.movingai import run

    r = run(movingai_dir / f"{name}.map", movingai_dir / f"{name}.map.scen", stride=4)
    assert r["scenarios"] >= 33  # every fourth scenario (arena has 130)
    assert r["jps_mismatches"] == 0 and r["optimal_mismatches"] == 0
    assert 0.9 < r["theta_star_mean_ratio"] < 1.0  # any-angle paths are shorter than grid optima


def test_both_scen_header_forms(movingai_dir):
    assert read_scen(movingai_dir / "arena.map.scen")[0].map_name == "arena.map"
    first = read_scen(movingai_dir / "den312d.map.scen")[0]
    # "0 den312d.map 65 81 61 72 60 72 1": x is the column, y the row
    assert first.start == (72, 61) and first.goal == (72, 60) and first.optimal_length == 1.0


def test_crlf_map_reads_like_lf(tmp_path, movingai_dir):
    raw = (movingai_dir / "Boston_0_256.map").read_bytes()
    assert b"\r\n" in raw
    lf = tmp_path / "lf.map"
    lf.write_bytes(raw.replace(b"\r\n", b"\n"))
    assert (read_map(lf).cells == read_map(movingai_dir / "Boston_0_256.map").cells).all()


MAP_OK = "type octile\nheight 2\nwidth 3\nmap\n.@.\nT.G\n"


def test_small_map_terrain(tmp_path):
    p = tmp_path / "m.map"
    p.write_text(MAP_OK)
    assert read_map(p).blocked().tolist() == [[False, True, False], [True, False, False]]


@pytest.mark.parametrize(
    "text, match",
    [
        ("height 2\nwidth 3\nmap\n...\n...\n", r"line 1: expected 'type"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n", "expected 2 map rows"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "line 6: expected 3 cells"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "line 6: unknown terrain 'x'"),
        ("type octile\nheight two\nwidth 3\nmap\n", "integers"),
        ("type octile\nheight 1\nwidth 1\nmap\n.\n.\n", "text after the last"),
    ],
)
def test_bad_map_files_name_file_and_line(tmp_path, text, match):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(InputFileError, match=match) as err:
        read_map(p)
    assert str(p) in str(err.value)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "empty"),
        ("version 7\n", "unsupported scenario version"),
        ("hello\n", "expected 'version 1'"),
        ("version 1\n0\tm.map\t3\t2\t0\t0\t1\n", "line 2: expected 9 columns"),
        ("version 1\n0\tm.map\t3\t2\t0\t0\t1\tx\t1.0\n", "line 2: non-numeric"),
        ("version 1\n0\tm.map\t3\t2\t5\t0\t1\t1\t1.0\n", "line 2: start x 5 outside"),
    ],
)
def test_bad_scen_files(tmp_path, text, match):
    p = tmp_path / "bad.scen"
    p.write_text(text)
    with pytest.raises(InputFileError, match=match):
        read_scen(p)


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError, match="file not found"):
        read_map(tmp_path / "nope.map")

import subprocess
import sys


def test_cli_runs_a_scenario_file(movingai_dir):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "tnapf_sim.movingai",
            str(movingai_dir / "arena.map"),
            str(movingai_dir / "arena.map.scen"),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "130/130 optima reproduced" in proc.stdout and "130/130 valid paths" in proc.stdout


def test_cli_bad_file_is_one_line(tmp_path, movingai_dir):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\n")
    proc = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.movingai", str(bad), str(movingai_dir / "arena.map.scen")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "bad.map" in proc.stderr

"""tnapf-sim movingai through ``main(argv)`` in this process (``python -m tnapf_sim.movingai`` itself
runs under a pseudo-terminal in test_terminal.py)."""


def test_cli_runs_a_scenario_file(movingai_dir, tnapf_sim_cli):
    proc = tnapf_sim_cli("movingai", movingai_dir / "arena.map", movingai_dir / "arena.map.scen")
    assert proc.returncode == 0, proc.stderr
    assert "130/130 optima reproduced" in proc.stdout and "130/130 valid paths" in proc.stdout


def test_cli_bad_file_is_one_line(tmp_path, movingai_dir, tnapf_sim_cli):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\n")
    proc = tnapf_sim_cli("movingai", bad, movingai_dir / "arena.map.scen")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "bad.map" in proc.stderr

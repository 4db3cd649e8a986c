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


def test_a_scenario_file_with_no_queries_is_refused(tmp_path, movingai_dir, tnapf_sim_cli):
    empty = tmp_path / "empty.scen"
    empty.write_text("version 1\n")
    proc = tnapf_sim_cli("movingai", movingai_dir / "arena.map", empty)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "empty.scen: no scenario lines after the header" in proc.stderr


def test_an_optimum_not_reproduced_is_named_by_its_line(tmp_path, movingai_dir, tnapf_sim_cli):
    lines = (movingai_dir / "arena.map.scen").read_text().splitlines()[:4]
    parts = lines[3].split()
    parts[8] = f"{float(parts[8]) + 0.5:.8f}"  # the third query's optimum, half a cell off
    lines[3] = "\t".join(parts)
    wrong = tmp_path / "wrong.scen"
    wrong.write_text("\n".join(lines) + "\n")
    proc = tnapf_sim_cli("movingai", movingai_dir / "arena.map", wrong)
    assert proc.returncode == 1, proc.stderr
    assert "2/3 optima reproduced" in proc.stdout
    assert f"wrong.scen: line 4: optimum {float(parts[8]):g} listed, octile A* found" in proc.stdout

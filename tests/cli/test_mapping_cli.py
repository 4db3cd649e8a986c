"""tnapf-sim mapping on a route too short for any filter update: figures it cannot give are n/a."""

import copy
import json

from tests.conftest import ROOT


def test_a_route_with_no_filter_update_prints_na_not_a_traceback(tmp_path, tnapf_sim_cli):
    world = (ROOT / "worlds" / "u_trap.yaml").read_text()
    world = world[: world.index("mapping_route:")] + "mapping_route:\n  - [0.7, 2.0]\n  - [0.75, 2.0]\n"
    path = tmp_path / "still.yaml"
    path.write_text(world)
    out = tmp_path / "m"
    done = tnapf_sim_cli("mapping", "--world", path, "--out", out)
    assert done.returncode == 0, done.stderr
    assert (
        "Traceback" not in done.stderr
        and "0 updates" in done.stdout
        and "median update n/a ms" in done.stdout
    )
    assert json.loads((out / "quality.json").read_text())["update_ms_median"] is None


# -- every output path is checked before any work, each refusal naming its flag ---------------

import pytest  # noqa: E402

from tnapf_sim.cli.mapping import main  # noqa: E402
from tnapf_sim.slam.quality import ate_aligned_rmse  # noqa: E402


@pytest.fixture
def no_drive(monkeypatch):
    """The simulated drive replaced by a failure: a refusal must come before it."""
    import tnapf_sim.nav.mapping_run as mapping_run

    def drive(*args, **kwargs):
        raise AssertionError("the drive started before the outputs were checked")

    monkeypatch.setattr(mapping_run, "run_mapping", drive)


def refused(argv, capsys) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [err]
    return err


def test_a_folder_named_as_the_log_is_refused_even_with_overwrite(tmp_path, capsys, no_drive):
    (tmp_path / "run.mcap").mkdir()
    err = refused(["--out", str(tmp_path / "m"), "--log", str(tmp_path / "run.mcap"), "--overwrite"], capsys)
    assert err.startswith(f"mapping: error: --log {tmp_path / 'run.mcap'}: is a folder")
    assert not (tmp_path / "m").exists()


def test_a_word_parameter_is_taken_and_checked_before_the_drive(tmp_path, capsys, no_drive):
    err = refused(["--out", str(tmp_path / "m"), "--param", "published_map=logodd"], capsys)
    assert err == "mapping: error: gmapping.published_map must be one of logodds, hit_ratio, got 'logodd'"
    assert not (tmp_path / "m").exists()
    # a valid word gets as far as the drive (which the fixture makes fail)
    with pytest.raises(AssertionError, match="the drive started"):
        main(["--out", str(tmp_path / "m"), "--param", "published_map=logodds"])


def test_log_names_are_checked_for_suffix_and_earlier_files(tmp_path, capsys, no_drive):
    err = refused(["--out", str(tmp_path / "m"), "--log", str(tmp_path / "run.txt")], capsys)
    assert "--log" in err and ".mcap" in err
    err = refused(["--out", str(tmp_path / "m"), "--carmen-log", str(tmp_path / "run.mcap")], capsys)
    assert "--carmen-log" in err and ".log or .clf" in err
    (tmp_path / "run.log").write_text("an earlier log\n")
    err = refused(["--out", str(tmp_path / "m"), "--carmen-log", str(tmp_path / "run.log")], capsys)
    assert "--carmen-log" in err and "--overwrite" in err
    assert (tmp_path / "run.log").read_text() == "an earlier log\n"
    # with --overwrite the checks pass and the drive is reached
    with pytest.raises(AssertionError, match="the drive started"):
        main(["--out", str(tmp_path / "m"), "--carmen-log", str(tmp_path / "run.log"), "--overwrite"])


def test_flags_of_a_simulated_drive_are_refused_with_input_and_the_other_way(tmp_path, capsys, no_drive):
    log = tmp_path / "a.log"
    log.write_text("FLASER 180 " + " ".join(["2.0"] * 180) + " 0 0 0 0 0 0 1 host 1\n")
    err = refused(
        ["--input", str(log), "--out", str(tmp_path / "m"), "--log", str(tmp_path / "x.mcap")], capsys
    )
    assert "--log" in err and "--input" in err
    err = refused(["--out", str(tmp_path / "m"), "--stretch", "2"], capsys)
    assert "--stretch" in err and "--input" in err
    assert not (tmp_path / "m").exists()


def test_an_input_mapping_repeated_with_overwrite_replaces_its_trajectories_folder(tmp_path, capsys):
    log = tmp_path / "a.log"
    lines = [
        f"FLASER 180 {' '.join(['2.0'] * 180)} {0.3 * k} 0 0 {0.3 * k} 0 0 {k} host {k}" for k in range(4)
    ]
    log.write_text("\n".join(lines) + "\n")
    out = tmp_path / "m"
    argv = ["--input", str(log), "--extent=-3,-3,4,3", "--out", str(out)]
    assert main(argv) == 0 and (out / "trajectories").is_dir()
    capsys.readouterr()
    err = refused(argv, capsys)
    assert "--overwrite" in err
    assert main([*argv, "--overwrite"]) == 0
    # a log with ground truth writes its reference too; the same folder overwritten from one
    # without keeps none of the first run's files (a folder of two runs misleads report)
    truth = [f"TRUEPOS {0.3 * k} 0 0 {0.3 * k} 0 0 {k} host {k}" for k in range(4)]
    log.write_text("\n".join(line for pair in zip(lines, truth, strict=True) for line in pair) + "\n")
    (out / "notes.txt").write_text("the user's own")
    assert main([*argv, "--overwrite"]) == 0
    assert (out / "trajectories" / "mapping_reference.tum").exists()
    log.write_text("\n".join(lines) + "\n")
    assert main([*argv, "--overwrite"]) == 0
    assert sorted(p.name for p in (out / "trajectories").iterdir()) == [
        "mapping_odometry.tum",
        "mapping_slam.tum",
    ]
    assert (out / "notes.txt").read_text() == "the user's own"


def test_a_corrected_log_with_perturbed_odometry_reports_ate_and_rpe_as_evo_does(tmp_path, capsys):
    """--perturb-odometry: the log's poses become the reference; quality.json's ATE and RPE per
    metre are evo's on the trajectories written (evo's file reader, time association and metrics)."""
    from evo.core import metrics, sync
    from evo.tools import file_interface

    log = ROOT / "tests" / "data" / "carmen" / "csail-slice.log.gz"
    out = tmp_path / "m"
    argv = ["--input", str(log), "--out", str(out), "--perturb-odometry", "0.05,2", "--param", "particles=5"]
    argv += ["--param", "linearUpdate=0.1"]
    assert main(argv) == 0
    assert "RPE per 1 m" in capsys.readouterr().out
    q = json.loads((out / "quality.json").read_text())
    assert q["odometry_from_reference"] == {"translation": 0.05, "rotation": 0.05, "drift_deg_per_m": 2.0}
    folder = out / "trajectories"
    ref = file_interface.read_tum_trajectory_file(str(folder / "mapping_reference.tum"))
    for name, prefix in (("mapping_slam.tum", ""), ("mapping_odometry.tum", "odometry_")):
        est = file_interface.read_tum_trajectory_file(str(folder / name))
        r, e = sync.associate_trajectories(ref, est, max_diff=1e-3)
        assert e.num_poses == q["updates"] + 1  # every update and the first scan
        ape = metrics.APE(metrics.PoseRelation.translation_part)
        ape.process_data((r, e))
        assert q[f"{prefix}ate_m"] == pytest.approx(ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-3)
        aligned = copy.deepcopy(e)
        aligned.align(r, correct_scale=False)  # evo_ape --align
        ape = metrics.APE(metrics.PoseRelation.translation_part)
        ape.process_data((r, aligned))
        assert q[f"{prefix}ate_aligned_m"] == pytest.approx(
            ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-3
        )
        # evo fits a 3-D motion, which may mirror a planar trajectory (tests/slam/test_radish.py):
        # the agreement above means no mirror image fits better here
        mirrored = aligned.positions_xyz[:, :2] * [1.0, -1.0]
        assert ate_aligned_rmse(mirrored, r.positions_xyz[:, :2]) > q[f"{prefix}ate_aligned_m"]
        for relation, key in (
            (metrics.PoseRelation.translation_part, "rpe_translation_rmse_m"),
            (metrics.PoseRelation.rotation_angle_deg, "rpe_rotation_rmse_deg"),
        ):
            m = metrics.RPE(relation, delta=1.0, delta_unit=metrics.Unit.meters, all_pairs=False)
            m.process_data((r, e))
            assert q[f"{prefix}{key}"] == pytest.approx(
                m.get_statistic(metrics.StatisticsType.rmse), abs=1e-3
            )
    assert q["odometry_rpe_rotation_rmse_deg"] > 0.5  # the drift shows in the odometry


def test_perturb_odometry_is_refused_without_input_and_when_malformed(tmp_path, capsys, no_drive):
    err = refused(["--out", str(tmp_path / "m"), "--perturb-odometry", "0.05,2"], capsys)
    assert "--perturb-odometry" in err and "--input" in err
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path / "m"), "--perturb-odometry", "0.05"])
    assert "expected REL,DEG_PER_M" in capsys.readouterr().err


def test_a_log_of_one_scan_maps_with_a_warning_and_strict_json(tmp_path, capsys):
    log = tmp_path / "one.log"
    log.write_text(f"FLASER 180 {' '.join(['2.0'] * 180)} 0 0 0 0 0 0 5.0 host 5.0\n")
    out = tmp_path / "m"
    assert main(["--input", str(log), "--extent=-3,-3,3,3", "--out", str(out)]) == 0
    done = capsys.readouterr()
    assert "the filter made no update" in done.err and "1 scan, 0 updates, 0 resamples" in done.out
    assert "nan" not in done.out

    def refuse(name):
        raise AssertionError(f"quality.json holds {name}, which JSON does not")

    quality = json.loads((out / "quality.json").read_text(), parse_constant=refuse)
    assert quality["update_ms_median"] is None


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--max-range", "-5"], "--max-range reads an --input recording; without one the simulator drives"),
        (["--extent=0,0,1,1"], "--extent reads an --input recording; without one the simulator drives"),
        (
            ["--odom-topic", "/foo"],
            "--odom-topic reads an --input recording; without one the simulator drives",
        ),
        (["--input", "x.log", "--world", "maze"], "--world sets up the simulated drive, and --input maps"),
        (["--input", "x.log", "--odometry-noise", "3"], "--odometry-noise sets up the simulated drive"),
        (["--input", "x.log", "--world", "corridor"], "--world sets up the simulated drive"),  # its default
        (["--odom-frame", "odom"], "--odom-frame reads an --input recording"),
        (["--input", "x.log", "--gui"], "--gui sets up the simulated drive, and --input maps a recording"),
    ],
)
def test_a_flag_of_the_other_kind_of_mapping_is_refused_not_passed_over(
    tmp_path, capsys, no_drive, extra, message
):
    err = refused(["--out", str(tmp_path / "m"), *extra], capsys)
    assert err.startswith(f"mapping: error: {message}"), err
    assert not (tmp_path / "m").exists()

"""CARMEN logs whose laser timestamps do not increase (all 0, or one constant too coarse to tell
the messages apart) are timed by message order, said so, and give TUM files evo can pair."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import ROOT
from tnapf_sim.cli.mapping import main
from tnapf_sim.errors import InputFileError
from tnapf_sim.logs.carmen import NOMINAL_HZ, carmen_recording, read_carmen

CSAIL_SLICE = ROOT / "tests" / "data" / "carmen" / "csail-slice.log.gz"
CORRIDOR_EXTENT = "--extent=-1,-1,6.5,7"


@pytest.fixture(scope="module")
def carmen_log(tmp_path_factory):
    """A simulated mapping drive written as a CARMEN log (ROBOTLASER1 and TRUEPOS, timed)."""
    root = tmp_path_factory.mktemp("carmen")
    done = subprocess.run(
        [sys.executable, "-m", "tnapf_sim.cli", "mapping", "--world", "corridor", "--out", str(root / "live"),
         "--carmen-log", str(root / "run.log")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return root / "run.log"


def zero_stamps(text: str) -> str:
    """Every message's ``ts host logger_ts`` tail written as ``0 host 0``."""
    return re.sub(r" (\S+) tnapf_sim (\S+)$", " 0 tnapf_sim 0", text, flags=re.M)


def evo_ape(estimate, reference):
    """APE rmse by evo, after pairing the two files by their stamps, and how many it paired."""
    from evo.core import metrics, sync
    from evo.tools import file_interface

    est = file_interface.read_tum_trajectory_file(str(estimate))
    ref = file_interface.read_tum_trajectory_file(str(reference))
    ref, est = sync.associate_trajectories(ref, est, max_diff=1e-6)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    return ape.get_all_statistics()["rmse"], len(est.timestamps)


def test_a_log_with_zero_stamps_maps_as_the_timed_log_and_evo_can_pair_it(carmen_log, tmp_path, capsys):
    untimed = tmp_path / "untimed.log"
    untimed.write_text(zero_stamps(carmen_log.read_text()))
    for name, log in (("timed", carmen_log), ("untimed", untimed)):
        assert main(["--input", str(log), CORRIDOR_EXTENT, "--out", str(tmp_path / name)]) == 0
        err = capsys.readouterr().err
        warned = f"the laser timestamps are all 0; each laser message is timed by its order at a nominal " \
                 f"{NOMINAL_HZ:g} Hz" in err  # fmt: skip
        assert warned == (name == "untimed")
    timed, again = (json.loads((tmp_path / n / "quality.json").read_text()) for n in ("timed", "untimed"))
    assert timed["timestamps_by_order_hz"] is None and again["timestamps_by_order_hz"] == NOMINAL_HZ
    assert again["timestamps_note"] == "the laser timestamps are all 0"
    # the filter never reads the stamps, and each TRUEPOS keeps its own laser message's time
    assert again["ate_m"] == timed["ate_m"] and again["odometry_ate_m"] == timed["odometry_ate_m"]
    assert (tmp_path / "timed" / "map.pgm").read_bytes() == (tmp_path / "untimed" / "map.pgm").read_bytes()
    folder = tmp_path / "untimed" / "trajectories"
    slam = np.loadtxt(folder / "mapping_slam.tum")
    assert (np.diff(slam[:, 0]) > 0).all()
    assert (np.diff(np.loadtxt(folder / "mapping_reference.tum")[:, 0]) > 0).all()
    rmse, paired = evo_ape(folder / "mapping_slam.tum", folder / "mapping_reference.tum")
    assert paired == len(slam) and rmse == pytest.approx(again["ate_m"], abs=1e-9)
    rmse, _ = evo_ape(folder / "mapping_odometry.tum", folder / "mapping_reference.tum")
    assert rmse == pytest.approx(again["odometry_ate_m"], abs=1e-9)


def test_the_csail_logs_constant_stamps_are_replaced_by_message_order(tmp_path, capsys):
    """Radish's CSAIL log writes every laser stamp as 1.13486e+09 (tests/data/carmen/README.md)."""
    recording, retimed = carmen_recording(CSAIL_SLICE)
    assert retimed == "the laser timestamps do not increase (39 messages, 1 distinct stamp: 38 repeats)"
    assert [s.time for s in recording.scans] == [k / NOMINAL_HZ for k in range(39)]
    assert recording.skipped == {"ODOM": 222, "unknown NEFF": 39}
    out = tmp_path / "csail"
    assert main(["--input", str(CSAIL_SLICE), "--param", "particles=5", "--out", str(out)]) == 0
    assert "do not increase" in capsys.readouterr().err
    assert json.loads((out / "quality.json").read_text())["timestamps_by_order_hz"] == NOMINAL_HZ
    stamps = np.loadtxt(out / "trajectories" / "mapping_slam.tum")[:, 0]
    assert len(stamps) > 1 and (np.diff(stamps) > 0).all()


def test_truepos_lines_take_the_time_of_the_laser_message_before_them(tmp_path):
    readings = " ".join(["2.0"] * 180)
    laser = f"FLASER 180 {readings} 0 0 0 0 0 0 0 host 0\n"
    truth = "TRUEPOS {x} 0 0 0 0 0 0 host 0\n"
    log = tmp_path / "untimed.log"
    log.write_text(
        truth.format(x=9) + laser + truth.format(x=1) + truth.format(x=2) + laser + truth.format(x=3)
    )
    rec = read_carmen(log)
    assert [s.time for s in rec.scans] == [0.0, 0.1]
    period = 1 / NOMINAL_HZ
    assert rec.reference_times.tolist() == [0.0, period / 2, period]
    assert rec.reference[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert rec.skipped == {"TRUEPOS before the first laser message (no laser time to give it)": 1}


def test_a_timed_log_keeps_its_stamps(carmen_log):
    recording, retimed = carmen_recording(carmen_log)
    assert retimed is None and recording.scans[1].time > 0.0


def _two_laser_log(stamped: bool, truth_between: bool) -> str:
    """Front (FLASER, heading 0) and rear (RLASER, 0.3 m behind, heading pi) scans in turn, the
    rear one 0.1 s after the front, and a TRUEPOS after each pair or between its two lines (then
    stamped with the front's time); every stamp 0 when not ``stamped``."""
    readings = " ".join(["2.0"] * 180)
    lines = []
    for k in range(4):
        t_front, t_rear = (0.2 * k, 0.2 * k + 0.1) if stamped else (0.0, 0.0)
        x = 0.1 * k
        front = f"FLASER 180 {readings} {x} 0 0 {x} 0 0 {t_front} host {t_front}"
        rear = f"RLASER 180 {readings} {x - 0.3} 0 3.14159 {x - 0.3} 0 3.14159 {t_rear} host {t_rear}"
        t_truth = t_front if truth_between else t_rear
        truth = f"TRUEPOS {x} 0.5 0 {x} 0 0 {t_truth} host {t_truth}"
        lines += [front, truth, rear] if truth_between else [front, rear, truth]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(("stamped", "truth_between"), [(True, False), (False, False), (False, True)])
def test_a_log_with_a_front_and_a_rear_laser_maps_the_front_one(tmp_path, stamped, truth_between):
    log = tmp_path / "two_lasers.log"
    log.write_text(_two_laser_log(stamped, truth_between))
    rec, retimed = carmen_recording(log)
    assert len(rec.scans) == 4 and (retimed is None) == stamped
    assert [p.x for p in rec.odometry] == pytest.approx([0.0, 0.1, 0.2, 0.3])
    assert all(p.yaw == 0.0 for p in rec.odometry)  # no half turn between neighbouring scans
    assert rec.skipped == {"RLASER messages (the rear laser; FLASER is mapped)": 4}
    assert rec.reference[:, 0].tolist() == pytest.approx([0.0, 0.1, 0.2, 0.3])
    if stamped:
        assert [s.time for s in rec.scans] == pytest.approx([0.0, 0.2, 0.4, 0.6])
        assert rec.reference_times.tolist() == pytest.approx([0.1, 0.3, 0.5, 0.7])
    else:  # each TRUEPOS takes the time of the front scan before it
        assert rec.reference_times.tolist() == pytest.approx([k / NOMINAL_HZ for k in range(4)])


def test_a_log_with_the_front_laser_in_both_formats_maps_robotlaser1(carmen_log, tmp_path):
    text = carmen_log.read_text()
    robot = [line.split() for line in text.splitlines() if line.startswith("ROBOTLASER1")]
    # each scan again as FLASER (no geometry: 180 readings), before its ROBOTLASER1
    flaser = iter(f"FLASER 180 {' '.join(['1.0'] * 180)} 0 0 0 0 0 0 {f[-3]} host {f[-1]}" for f in robot)
    doubled = "\n".join(next(flaser) + "\n" + line if line.startswith("ROBOTLASER1") else line
                        for line in text.splitlines())  # fmt: skip
    log = tmp_path / "doubled.log"
    log.write_text(doubled + "\n")
    once, _ = carmen_recording(carmen_log)
    twice, retimed = carmen_recording(log)
    assert retimed is None and len(twice.scans) == len(once.scans) == len(robot)
    assert all(
        np.array_equal(a.ranges, b.ranges, equal_nan=True)
        for a, b in zip(once.scans, twice.scans, strict=True)
    )
    assert np.array_equal(twice.reference, once.reference)
    assert twice.skipped["FLASER messages (the front laser again; ROBOTLASER1 is mapped)"] == len(robot)


def _timed_log(truth_stamp) -> str:
    """Four FLASER scans at 0.5 s steps from 10 s, each followed by a TRUEPOS stamped
    ``truth_stamp(k)``."""
    readings = " ".join(["2.0"] * 180)
    lines = []
    for k in range(4):
        t = 10.0 + 0.5 * k
        lines.append(f"FLASER 180 {readings} {0.1 * k} 0 0 {0.1 * k} 0 0 {t} host {t}")
        lines.append(f"TRUEPOS {0.1 * k} 0.5 0 0 0 0 {truth_stamp(k)} host 0")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("stamp", "why"),
    [
        (lambda k: 10.25 + 0.5 * k, None),  # their own clock, a quarter step after each scan
        (lambda k: "nan", "do not increase"),
        (lambda k: 20.0 - k, "do not increase"),
        (lambda k: 1.7e9 + k, "span 0% of the laser messages' 10-11.5 s"),
    ],
    ids=["own", "nan", "backwards", "other-clock"],
)
def test_truepos_stamps_that_cannot_pair_with_the_scans_take_the_scans_times(tmp_path, stamp, why):
    log = tmp_path / "truth.log"
    log.write_text(_timed_log(stamp))
    rec, retimed = carmen_recording(log)
    assert retimed is None and [s.time for s in rec.scans] == [10.0, 10.5, 11.0, 11.5]
    if why is None:
        assert rec.reference_times.tolist() == [10.25, 10.75, 11.25, 11.75] and rec.skipped == {}
        return
    # each TRUEPOS after scan k: that scan's time (one TRUEPOS per scan), the last a step on
    assert rec.reference_times.tolist() == [10.0, 10.5, 11.0, 11.5]
    (key,) = rec.skipped
    assert key == f"TRUEPOS stamps that {why} (each pose takes the time of the laser message before it)"
    assert rec.skipped[key] == 4


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("FLASER 180", "FLASER 179"), "191 fields where 179 readings make 190"),
        (("FLASER 180", "FLASER 181"), "191 fields where 181 readings make 192"),
    ],
)
def test_a_laser_count_that_does_not_fit_its_line_is_refused(tmp_path, edit, message):
    text = _timed_log(lambda k: 10.25 + 0.5 * k).replace(*edit, 1)
    log = tmp_path / "bad.log"
    log.write_text(text)
    with pytest.raises(InputFileError, match=r"bad.log: line 1: malformed FLASER message \(") as info:
        read_carmen(log)
    assert message in str(info.value)


def test_a_robotlaser1_line_a_field_short_is_refused(carmen_log, tmp_path):
    lines = carmen_log.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("ROBOTLASER1"))
    lines[first] = lines[first].rsplit(" ", 1)[0]  # without its logger stamp: a field short
    log = tmp_path / "bad.log"
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(
        InputFileError, match=rf"line {first + 1}: malformed ROBOTLASER1 message .* fields where"
    ):
        read_carmen(log)


def test_laser_stamps_that_are_not_numbers_are_named_so(tmp_path):
    readings = " ".join(["2.0"] * 180)
    stamps = ["0.0", "nan", "0.2", "inf"]
    log = tmp_path / "nan.log"
    log.write_text("".join(f"FLASER 180 {readings} 0 0 0 0 0 0 {t} host 0\n" for t in stamps))
    _, retimed = carmen_recording(log)
    assert retimed == (
        "the laser timestamps do not increase (4 messages, 2 distinct stamps: 2 stamps not a finite number)"
    )


def test_a_log_without_a_laser_message_read_says_what_it_held(tmp_path):
    readings = " ".join(["2.0"] * 180)
    log = tmp_path / "rear2.log"
    log.write_text("".join(f"ROBOTLASER2 {readings}\nODOM 0 0 0 0 0 0 {k} h {k}\n" for k in range(3)))
    with pytest.raises(Exception, match=r"rear2.log: no scans with odometry to map from "
                       r"\(it held 3 unknown ROBOTLASER2, 3 ODOM\)$"):  # fmt: skip
        read_carmen(log)

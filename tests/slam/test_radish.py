"""The Radish logs as a benchmark: odometry made from corrected poses, and ATE / RPE as evo has
them (evo's own API is the oracle)."""

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from evo.core import metrics
from evo.core.trajectory import PoseTrajectory3D
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from tnapf_sim.logs.carmen import read_carmen
from tnapf_sim.slam.quality import ate_aligned_rmse, ate_rmse, rpe
from tnapf_sim.slam.recorded import OdometryNoise, Recording, perturb_odometry
from tnapf_sim.types import Pose2D, Scan

DATA = Path(__file__).resolve().parents[1] / "data" / "carmen"


def straight(n: int) -> Recording:
    scan = Scan(0.0, np.zeros(2), np.ones(2), np.ones(2, bool), 0.1, 10.0)
    scans = [Scan(float(k), scan.angles, scan.ranges, scan.valid, 0.1, 10.0) for k in range(n)]
    return Recording("straight", scans, [Pose2D(float(k), 0.0, 0.0) for k in range(n)])


def test_drift_alone_turns_the_odometry_by_its_degrees_per_metre():
    out = perturb_odometry(straight(3), OdometryNoise(0.0, 0.0, 2.0), seed=1)
    a = math.radians(2.0)
    expected = [(0.0, 0.0, 0.0), (1.0, 0.0, a), (1.0 + math.cos(a), math.sin(a), 2 * a)]
    assert np.allclose([p.as_array() for p in out.odometry], expected, atol=1e-12)
    assert np.array_equal(out.reference, [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    assert np.array_equal(out.reference_times, [0.0, 1.0, 2.0])


def test_the_noise_is_seeded_and_no_noise_gives_the_reference_back():
    rec = read_carmen(DATA / "csail-slice.log.gz")
    noise = OdometryNoise()
    a = perturb_odometry(rec, noise, seed=4)
    b = perturb_odometry(rec, noise, seed=4)
    c = perturb_odometry(rec, noise, seed=5)
    assert a.odometry == b.odometry and a.odometry != c.odometry
    same = perturb_odometry(rec, OdometryNoise(0.0, 0.0, 0.0), seed=4)
    back = np.array([p.as_array() for p in same.odometry])
    assert np.allclose(back[:, :2], same.reference[:, :2], atol=1e-9)
    assert np.allclose(np.angle(np.exp(1j * (back[:, 2] - same.reference[:, 2]))), 0.0, atol=1e-9)
    with pytest.raises(ValueError, match="translation must be a non-negative number"):
        OdometryNoise(translation=-0.1)


def evo_trajectory(poses: np.ndarray, times: np.ndarray) -> PoseTrajectory3D:
    xyz = np.column_stack([poses[:, 0], poses[:, 1], np.zeros(len(poses))])
    quat = Rotation.from_euler("z", poses[:, 2:3]).as_quat()  # x, y, z, w
    return PoseTrajectory3D(xyz, quat[:, [3, 0, 1, 2]], times)


def evo_value(metric, ref, est) -> float:
    metric.process_data((ref, est))
    return metric.get_statistic(metrics.StatisticsType.rmse)


def test_ate_and_rpe_per_metre_agree_with_evo_on_a_perturbed_log():
    rec = perturb_odometry(read_carmen(DATA / "radish" / "intel-corrected.log.gz"), OdometryNoise(), seed=0)
    est = np.array([p.as_array() for p in rec.odometry])[::3]
    ref, times = rec.reference[::3], rec.reference_times[::3]
    ours = rpe(est, ref, delta=1.0)
    assert ours["rpe_pairs"] > 100  # a long log: many 1 m segments
    r, e = evo_trajectory(ref, times), evo_trajectory(est, times)
    ape = evo_value(metrics.APE(metrics.PoseRelation.translation_part), r, e)
    per_m = {"delta": 1.0, "delta_unit": metrics.Unit.meters, "all_pairs": False}
    rpe_t = evo_value(metrics.RPE(metrics.PoseRelation.translation_part, **per_m), r, e)
    rpe_r = evo_value(metrics.RPE(metrics.PoseRelation.rotation_angle_deg, **per_m), r, e)
    assert ate_rmse(est, ref) == pytest.approx(ape, abs=1e-3)
    # evo_ape --align fits a 3-D rigid motion, which may turn a planar trajectory over: the
    # mirror image of this far-drifted odometry fits better (31.85 against 31.99 m), and evo
    # takes it. A planar robot cannot be mirrored, so ours fits a turn in the plane only.
    mirrored = est * [1.0, -1.0, -1.0]
    assert ate_aligned_rmse(mirrored, ref) == pytest.approx(evo_aligned(r, e), abs=1e-3)
    assert ate_aligned_rmse(est, ref) > evo_aligned(r, e) + 0.1
    assert ours["rpe_translation_rmse_m"] == pytest.approx(rpe_t, abs=1e-3)
    assert ours["rpe_rotation_rmse_deg"] == pytest.approx(rpe_r, abs=1e-3)
    assert ape > 0.5 and rpe_r > 1.0  # the drift shows: a test that could fail


def evo_aligned(ref, est) -> float:
    aligned = copy.deepcopy(est)
    aligned.align(ref, correct_scale=False)  # evo_ape --align
    return evo_value(metrics.APE(metrics.PoseRelation.translation_part), ref, aligned)


def test_the_aligned_ate_agrees_with_evo_where_no_mirror_fits_better():
    rec = read_carmen(DATA / "radish" / "intel-corrected.log.gz")
    rec = perturb_odometry(rec, OdometryNoise(0.02, 0.02, 0.5), seed=0)
    est = np.array([p.as_array() for p in rec.odometry])[::3]
    ref, times = rec.reference[::3], rec.reference_times[::3]
    r, e = evo_trajectory(ref, times), evo_trajectory(est, times)
    ours = ate_aligned_rmse(est, ref)
    assert ours == pytest.approx(evo_aligned(r, e), abs=1e-3)
    assert ours < 0.7 * ate_rmse(est, ref)  # part of the drift's error is a turn of the whole
    assert ate_aligned_rmse(est * [1.0, -1.0, -1.0], ref) > ours


def test_the_aligned_ate_forgives_a_rigid_motion_of_the_whole_and_nothing_else():
    ref = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 3.0, 0.0], [0.0, 3.0, 0.0]])
    a = math.radians(30.0)
    turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    moved = ref.copy()
    moved[:, :2] = ref[:, :2] @ turn.T + [5.0, -2.0]
    assert ate_aligned_rmse(moved, ref) == pytest.approx(0.0, abs=1e-12)
    assert ate_rmse(moved, ref) > 4.0
    # one corner 0.4 m off: the best rigid fit spreads the error over the four, below the
    # translation-only fit's 0.4 * sqrt(3) / 4; scipy's search over (turn, shift) is the oracle
    bent = ref.copy()
    bent[2, 0] += 0.4

    def rmse(q):
        c, s = math.cos(q[0]), math.sin(q[0])
        xy = bent[:, :2] @ np.array([[c, s], [-s, c]]) + q[1:]
        return math.sqrt(np.mean(np.sum((xy - ref[:, :2]) ** 2, axis=1)))

    best = minimize(rmse, np.zeros(3), method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-12})
    fit = ate_aligned_rmse(bent, ref)
    assert fit == pytest.approx(best.fun, abs=1e-6)
    assert fit < 0.4 * math.sqrt(3) / 4 < ate_rmse(bent, ref) == pytest.approx(0.2)
    mirror = ref.copy()
    mirror[:, 0] = -ref[:, 0]  # no rotation lays a mirror image on the original
    assert ate_aligned_rmse(mirror, ref) > 1.0

import math

import numpy as np
import pytest

from tnapf_sim.sim import LidarConfig, SimConfig, Simulation
from tnapf_sim.sim.lidar import apply_range_model, beam_angles
from tnapf_sim.types import Pose2D, Scan, Twist2D

from .helpers import box_room, exact_ranges


def test_beams_are_one_degree_apart_from_minus_pi():
    a = beam_angles(360)
    assert a[0] == -math.pi and np.allclose(np.diff(a), math.radians(1.0))


@pytest.mark.parametrize("start", [Pose2D(1.3, 1.1, 0.4), Pose2D(3.2, 2.4, -2.0), Pose2D(0.6, 2.2, 3.0)])
def test_noiseless_ranges_match_exact_geometry_within_1mm(start):
    world = box_room(start)
    with Simulation(world, SimConfig().noiseless(), start=start) as sim:
        record = sim.last_scan
        position, rotation = sim.robot.lidar_frame()
    scan = record.scan
    expected = exact_ranges(world, position, rotation, scan.angles)
    assert scan.valid.all()  # a closed room: every beam hits something in range
    assert np.max(np.abs(scan.ranges - expected)) < 1e-3
    assert scan.time == 0.0 and record.true_pose.distance_to(start) < 1e-3


def test_beams_past_range_max_or_short_of_range_min_are_flagged_not_clipped():
    start = Pose2D(0.35, 1.5, 0.0)  # lidar 0.35 m from the x = 0 wall
    cfg = SimConfig(lidar=LidarConfig(range_min=0.4, range_max=2.0)).noiseless()
    with Simulation(box_room(start), cfg, start=start) as sim:
        scan = sim.last_scan.scan
        position, rotation = sim.robot.lidar_frame()
    exact = exact_ranges(box_room(start), position, rotation, scan.angles)
    far, near = exact > 2.0, exact < 0.4
    assert far.any() and near.any()
    assert np.all(scan.ranges[far] == np.inf) and np.all(scan.ranges[near] == -np.inf)
    assert not scan.valid[far | near].any() and scan.valid[~(far | near)].all()
    assert np.all(scan.ranges[scan.valid] <= 2.0)
    assert len(scan.points()) == scan.valid.sum()


def test_noise_model_statistics():
    cfg = LidarConfig(noise_fraction=0.01, noise_min=0.0005, dropout=0.05)
    rng = np.random.default_rng(7)
    true = np.tile(np.linspace(0.3, 8.0, 360), 200)
    ranges = apply_range_model(true, cfg, rng)
    dropped = np.isnan(ranges)
    assert abs(dropped.mean() - 0.05) < 0.005
    z = (ranges[~dropped] - true[~dropped]) / np.maximum(0.0005, 0.01 * true[~dropped])
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1.0) < 0.02
    # the error grows with range: 1 % at 8 m is 8 cm, at 0.3 m it is 3 mm
    far = true[~dropped] > 7.0
    near = true[~dropped] < 1.0
    err = ranges[~dropped] - true[~dropped]
    assert 0.06 < err[far].std() < 0.09 and err[near].std() < 0.01


def test_noise_in_the_simulator_follows_the_model():
    world = box_room()
    with Simulation(world, SimConfig(), seed=11) as sim:
        position, rotation = sim.robot.lidar_frame()
        exact = exact_ranges(world, position, rotation, sim.last_scan.scan.angles)
        scans = [sim.last_scan.scan]
        for _ in range(200):  # standing still: 10 s, 55 scans
            scans.extend(r.scan for r in sim.step(Twist2D()).scans)
    ranges = np.array([s.ranges for s in scans])
    valid = np.array([s.valid for s in scans])
    assert len(scans) == 1 + 2400 // 44
    assert abs((~valid).mean() - 0.01) < 0.005  # default dropout, nothing out of range here
    assert np.isnan(ranges[~valid]).all()
    z = (ranges - exact)[valid] / np.maximum(0.0005, 0.01 * np.broadcast_to(exact, ranges.shape)[valid])
    assert abs(z.mean()) < 0.05 and abs(z.std() - 1.0) < 0.05


def test_scan_value_is_read_only_and_consistent():
    s = Scan(0.0, [0.0, 1.0], [1.0, np.inf], [True, False], 0.15, 12.0)
    with pytest.raises(ValueError):
        s.ranges[0] = 2.0
    with pytest.raises(ValueError, match="equally long"):
        Scan(0.0, [0.0], [1.0, 2.0], [True, True], 0.15, 12.0)

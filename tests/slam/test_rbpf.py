import math

import numpy as np
import pytest

from tests.sim.helpers import box_room, exact_ranges
from tnapf_sim.grid import FREE, OCCUPIED, UNKNOWN
from tnapf_sim.sim.config import LidarConfig
from tnapf_sim.sim.lidar import apply_range_model, beam_angles
from tnapf_sim.slam import GmappingConfig, GmappingLite, MapExtent
from tnapf_sim.slam import _kernels as K
from tnapf_sim.slam.quality import ate_rmse, map_quality
from tnapf_sim.types import Pose2D, Scan
from tnapf_sim.world import rasterize_like

ANGLES = beam_angles(360)
EXTENT = MapExtent(-1.0, -1.0, 5.0, 4.0)
ROOM = box_room()


DEFAULT_LIDAR = LidarConfig()
FAST = GmappingConfig(linearUpdate=0.2, particles=10)


def scan_at(pose: Pose2D, rng, t=0.0, lidar=DEFAULT_LIDAR) -> Scan:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    exact = exact_ranges(ROOM, np.array([pose.x, pose.y, 0.15]), rot, ANGLES)
    ranges = apply_range_model(exact, lidar, rng)
    return Scan(t, ANGLES, ranges, np.isfinite(ranges), lidar.range_min, lidar.range_max)


def drive(n=25, drift=0.02):
    """True poses along the room and odometry that drifts (heading error growing with distance)."""
    truth, odom = [], []
    for k in range(n):
        x = 0.6 + 0.12 * k
        y = 2.1 + 0.2 * math.sin(k / 5)
        yaw = 0.2 * math.cos(k / 5)
        truth.append(Pose2D(x, y, yaw))
        err = drift * k
        odom.append(Pose2D(x + 0.3 * err, y - err, yaw + err))
    return truth, odom


def run(config=FAST, seed=0, scans=None, n=25):
    truth, odom = drive(n)
    rng = np.random.default_rng(1)
    slam = GmappingLite(config, EXTENT, truth[0], seed=seed)
    infos = []
    ref = []
    for k, (t, o) in enumerate(zip(truth, odom, strict=True)):
        scan = scans(k) if scans else scan_at(t, rng, 0.2 * k)
        info = slam.process(scan, o)
        infos.append(info)
        if info.updated:
            ref.append(t.as_array())
    return slam, infos, np.array(ref), truth, odom


def test_filter_beats_drifting_odometry_and_maps_the_room():
    slam, infos, ref, truth, odom = run()
    est = slam.trajectory()
    assert slam.updates >= 10
    odo = np.array([o.as_array() for o, i in zip(odom, infos, strict=True) if i.updated])
    assert ate_rmse(est, ref) < 0.03 < ate_rmse(odo, ref)
    grid = slam.publish()
    q = map_quality(grid, rasterize_like(ROOM, grid), grid.world_to_cell(1.0, 2.0))
    assert q["occupied_f1"] > 0.9
    assert set(np.unique(grid.cells)) <= {FREE, OCCUPIED, UNKNOWN}


def test_same_seed_same_map_bytes():
    a = run(seed=3)[0].publish().cells.tobytes()
    b = run(seed=3)[0].publish().cells.tobytes()
    assert a == b


def test_standing_still_never_updates():
    pose = Pose2D(1.0, 2.0, 0.3)
    rng = np.random.default_rng(0)
    slam = GmappingLite(GmappingConfig(particles=5), EXTENT, pose)
    assert slam.process(scan_at(pose, rng), pose).updated  # the first scan starts the map
    infos = [slam.process(scan_at(pose, rng, 0.2 * k), pose) for k in range(1, 30)]
    assert not any(i.updated for i in infos) and slam.updates == 0
    # standing still draws no motion noise: every particle is still exactly at the start
    assert np.all(slam.poses == np.array([pose.x, pose.y, pose.yaw]))


def test_all_invalid_scans_are_harmless():
    truth, odom = drive(12)
    nan_scan = Scan(0.0, ANGLES, np.full(360, np.nan), np.zeros(360, bool), 0.15, 12.0)
    slam, infos, *_ = run(scans=lambda k: nan_scan, n=12)
    assert slam.updates > 0 and not slam.publish().occupied.any()
    assert not slam.publish().free.any()  # dropped beams say nothing, not even free space
    # beams with no return clear free space up to maxUrange and mark nothing occupied
    inf_scan = Scan(0.0, ANGLES, np.full(360, np.inf), np.zeros(360, bool), 0.15, 12.0)
    cfg = GmappingConfig(linearUpdate=0.2, particles=4, maxUrange=1.0)
    slam = GmappingLite(cfg, EXTENT, Pose2D(2.0, 1.5))
    slam.process(inf_scan, Pose2D(2.0, 1.5))
    grid = slam.publish()
    assert not grid.occupied.any()
    free_xy = grid.cells_to_world(np.argwhere(grid.free))
    radii = np.hypot(free_xy[:, 0] - 2.0, free_xy[:, 1] - 1.5)
    assert 0.8 < radii.max() <= 1.0 + 0.05 * math.sqrt(2)


def test_dropouts_do_not_break_localisation():
    lidar = LidarConfig(dropout=0.3)
    truth, _ = drive()
    rng = np.random.default_rng(5)
    slam, infos, ref, *_ = run(scans=lambda k: scan_at(truth[k], rng, 0.2 * k, lidar))
    assert ate_rmse(slam.trajectory(), ref) < 0.04


def test_integrate_scan_marks_free_cells_then_the_hit():
    logodds = np.zeros((10, 10), np.float32)
    ranges = np.array([0.42, 0.3])
    angles = np.array([0.0, math.pi / 2])
    kinds = np.array([1, 2])  # a hit 0.42 m ahead; nothing along +y within 0.3 m
    no_hits = np.zeros((0, 0, 3), np.float32)

    def integrate():
        K.integrate_scan(
            logodds, no_hits, 0.0, 0.0, 0.1, 0.05, 0.05, 0.0, ranges, angles, kinds, 0.85, -0.4, -2.0, 3.5
        )

    integrate()
    assert logodds[0, 4] == pytest.approx(0.85)  # end cell occupied
    assert np.allclose(logodds[0, 1:4], -0.4)  # cells before it free
    assert logodds[0, 0] == pytest.approx(-0.8)  # the robot's own cell: freed by both beams
    assert np.allclose(logodds[1:4, 0], -0.4) and (logodds > 0).sum() == 1
    for _ in range(10):
        integrate()
    assert logodds.max() == pytest.approx(3.5) and logodds.min() == pytest.approx(-2.0)  # clamped


def test_degenerate_weights_trigger_resampling():
    slam = GmappingLite(GmappingConfig(particles=8), EXTENT, Pose2D(1.0, 1.0))
    slam.log_weights = np.array([0.0] + [-1e4] * 7)
    slam.total_log_weights = slam.log_weights.copy()
    slam.poses[0] = (2.0, 2.0, 0.0)
    weights = slam._normalised_weights()
    assert 1.0 / np.sum(weights**2) == pytest.approx(1.0)
    slam._resample(weights)
    assert np.all(slam.poses[:, 0] == 2.0) and np.all(slam.log_weights == 0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"particles": 0}, "gmapping.particles must be an integer of at least 1"),
        ({"srr": -0.1}, "srr must be a non-negative number"),
        ({"delta": 0.0}, "delta must be a positive number"),
        ({"resampleThreshold": 1.5}, "strictly between 0 and 1"),
        ({"free_thresh": 0.7}, "must be below occupied_thresh"),
        ({"p_occ": 0.4}, "must exceed 0.5"),
    ],
)
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GmappingConfig(**kwargs)
    with pytest.raises(ValueError, match="did you mean 'particles'"):
        GmappingConfig().with_overrides({"particle": 3})


def test_tiled_maps_equal_dense_maps_rebuilt_from_each_particles_trajectory():
    """Each particle's tiled map (tiles shared along the resampling ancestry, copied on write) is,
    to the bit, the dense map its own trajectory and the scans give."""
    slam, *_ = run(GmappingConfig(linearUpdate=0.2, particles=6, resampleThreshold=0.9), seed=2)
    assert slam.resamples >= 2
    for i in range(6):
        logodds = np.zeros(slam.shape, np.float32)
        hits = np.zeros((*slam.shape, 3), np.float32)
        for pose, scan in zip(slam.trajectory(i), slam.scans, strict=True):
            slam._integrate(logodds, hits, pose, slam._beams(scan))
        tiled, tiled_hits = slam.particle_map(i)
        assert np.array_equal(tiled, logodds) and np.array_equal(tiled_hits, hits)


def test_resampled_particles_share_their_tiles():
    slam = GmappingLite(GmappingConfig(particles=8), EXTENT, Pose2D(1.0, 1.0))
    rng = np.random.default_rng(0)
    slam.process(scan_at(Pose2D(1.0, 1.0), rng), Pose2D(1.0, 1.0))
    one = len(np.unique(slam._tables[0][slam._tables[0] >= 0]))
    assert slam.tiles_in_use()[0] == 8 * one  # each particle wrote its own tiles
    weights = np.zeros(8)
    weights[3] = 1.0
    slam._resample(weights)  # every survivor descends from particle 3: one set of tiles
    assert slam.tiles_in_use()[0] == one
    assert (slam._tables == slam._tables[3]).all()


def test_iterations_count_halvings_as_gmapping_does(monkeypatch):
    # gmapping's optimize tries optRecursiveIterations + 1 step sizes; the shared climb is given
    # the sizes, so iterations=5 (gmapping's default) climbs lstep .. lstep / 32
    import inspect

    import tnapf_sim.slam.rbpf as rbpf

    assert GmappingConfig().iterations == 5
    sizes = []
    real = rbpf.match_particles
    signature = inspect.signature(real.py_func)

    def recording_match(*args):
        sizes.append(signature.bind(*args).arguments["iterations"])
        return real(*args)

    monkeypatch.setattr(rbpf, "match_particles", recording_match)
    rng = np.random.default_rng(0)
    for iterations in (0, 5):
        slam = GmappingLite(GmappingConfig(particles=2, iterations=iterations, linearUpdate=0.0), EXTENT,
                            Pose2D(1.0, 1.0, 0.0))  # fmt: skip
        slam.process(scan_at(Pose2D(1.0, 1.0, 0.0), rng), Pose2D(1.0, 1.0, 0.0))
        slam.process(scan_at(Pose2D(1.1, 1.0, 0.0), rng), Pose2D(1.1, 1.0, 0.0))
    assert sizes == [1, 6]

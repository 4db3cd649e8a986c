import pytest

from tnapf_sim.nav.scripted import play_twists
from tnapf_sim.sim import SimConfig, Simulation
from tnapf_sim.types import Pose2D, Twist2D

from .helpers import box_room

RADIUS = 0.176


def test_driving_into_a_wall_is_one_episode_at_the_wall():
    start = Pose2D(2.0, 1.5, 0.0)  # facing the x = 4 wall, 2 m away
    with Simulation(box_room(start), SimConfig().noiseless(), start=start) as sim:
        assert sim.collisions == ()
        # drive on for 4 s after reaching the wall: pushing, grinding, bouncing
        play_twists(sim, [(Twist2D(0.3, 0.0), 1.0 + (2.0 - RADIUS - 0.15) / 0.3 + 4.0), (Twist2D(), 1.0)])
        episodes = sim.collisions
        min_clearance = sim.min_clearance
    assert len(episodes) == 1
    (hit,) = episodes
    assert hit.obstacle == "walls[0] segment 1"
    assert hit.point[0] == pytest.approx(4.0, abs=0.005)
    assert hit.pose.x == pytest.approx(4.0 - RADIUS, abs=0.01)
    assert hit.point[1] == pytest.approx(1.5, abs=0.05)
    # reached after 1 s of ramp (0.15 m) and the rest at 0.3 m/s
    assert hit.start_time == pytest.approx(1.0 + (2.0 - RADIUS - 0.15) / 0.3, abs=0.1)
    assert hit.end_time > hit.start_time + 3.0
    assert min_clearance <= 0.0


def test_two_separate_bumps_are_two_episodes():
    start = Pose2D(3.5, 1.5, 0.0)
    with Simulation(box_room(start), SimConfig().noiseless(), start=start) as sim:
        bump = [(Twist2D(0.2, 0.0), 2.5), (Twist2D(-0.2, 0.0), 2.5), (Twist2D(), 1.0)]
        play_twists(sim, bump + bump)
        assert len(sim.collisions) == 2
        assert all(e.obstacle == "walls[0] segment 1" for e in sim.collisions)


def test_a_near_miss_is_no_collision():
    start = Pose2D(2.0, 0.25, 0.0)  # base edge 7.4 cm from the y = 0 wall, driving along it
    with Simulation(box_room(start), SimConfig().noiseless(), start=start) as sim:
        play_twists(sim, [(Twist2D(0.3, 0.0), 2.0), (Twist2D(), 1.0)])
        assert sim.collisions == ()
        assert 0.0 < sim.min_clearance < 0.08

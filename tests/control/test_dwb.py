"""Nav2's DWB (control.dwb): the dynamic window, the trajectory generator against hand-worked
arcs, each default critic on a tiny case worked by hand, and the planner's choices on a straight
corridor with and without an obstacle ahead."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tnapf_sim.control.cost_view import CostView, with_inscribed_radius
from tnapf_sim.control.dwb import (
    DWB,
    DWBConfig,
    generate_trajectories,
    sample_twists,
    step_counts,
    window_samples,
)
from tnapf_sim.control.dwb_critics import LocalProblem, score_all
from tnapf_sim.control.dwb_state import OscillationTracker, RotateToGoalState
from tnapf_sim.control.path_utils import densify
from tnapf_sim.control.plan_segment import plan_segment
from tnapf_sim.types import Pose2D, Twist2D

RES = 0.05


def test_the_window_spans_what_the_limits_reach_in_sim_time_and_puts_zero_in():
    # from rest, 0.3 m/s^2 over 1.7 s reaches 0.51 > 0.26: the whole range, 20 samples
    xs = window_samples(0.0, 0.0, 0.26, 0.3, -0.36, 1.7, 20)
    assert len(xs) == 20 and xs[0] == 0.0 and xs[-1] == pytest.approx(0.26)
    assert np.allclose(np.diff(xs), 0.26 / 19)
    # -1..1 in 19 steps of 2/19 does not meet 0: the iterator puts it in, once
    ths = window_samples(0.0, -1.0, 1.0, 3.2, -3.2, 1.7, 20)
    assert len(ths) == 21 and ths.count(0.0) == 1 and ths[10] == 0.0
    # 0.5 rad/s with +0.1 / -0.2 rad/s^2 for 1 s: from 0.3 to 0.6
    assert window_samples(0.5, -1.0, 1.0, 0.1, -0.2, 1.0, 3) == pytest.approx([0.3, 0.45, 0.6])
    # a current speed beyond the bounds is brought inside first
    assert window_samples(2.0, 0.0, 0.26, 0.3, -0.36, 0.1, 5)[-1] == pytest.approx(0.26)


def test_standing_still_is_no_sample_and_the_counts_follow_the_window():
    twists = sample_twists(DWBConfig(), Twist2D())
    assert len(twists) == 20 * 21 - 1  # every (vx, vtheta) pair but (0, 0)
    assert not np.any((twists[:, 0] == 0) & (twists[:, 1] == 0))
    # x outer, theta inner: XYThetaIterator's order
    assert twists[0].tolist() == [0.0, -1.0] and twists[-1].tolist() == pytest.approx([0.26, 1.0])


def test_steps_are_set_by_the_linear_or_the_angular_granularity():
    twists = np.array([[0.26, 1.0], [0.2, 0.0], [0.0, 0.0]])
    # ceil(max(0.26 * 1.7 / 0.05, 1.0 * 1.7 / 0.025)) = 68; ceil(0.2 * 1.7 / 0.05) = 7; at least 1
    assert step_counts(DWBConfig(), twists).tolist() == [68, 7, 1]
    assert step_counts(DWBConfig(discretize_by_time=True), twists).tolist() == [4, 4, 4]


def test_a_straight_trajectory_accelerates_within_the_limit_then_holds_the_speed():
    cfg = DWBConfig()
    poses, steps = generate_trajectories(cfg, Pose2D(1.0, 2.0, 0.0), Twist2D(), np.array([[0.2, 0.0]]))
    n = 7
    dt = 1.7 / n
    # by hand: v_k = min(0.2, 0.3 * k * dt), each step moving v_k * dt
    expected_x = 1.0 + sum(min(0.2, 0.3 * k * dt) * dt for k in range(1, n + 1))
    assert steps.tolist() == [n]
    assert poses[0, -1, 0] == pytest.approx(expected_x, abs=1e-12)
    assert poses[0, 1, 0] == pytest.approx(1.0 + 0.3 * dt * dt)
    assert np.all(poses[0, :, 1] == 2.0) and np.all(poses[0, :, 2] == 0.0)


def test_an_arc_at_a_steady_twist_is_a_regular_polygon_of_the_twist():
    cfg = DWBConfig()
    v, w = 0.2, 0.5
    poses, steps = generate_trajectories(cfg, Pose2D(0.0, 0.0, 0.3), Twist2D(v, w), np.array([[v, w]]))
    n = int(steps[0])
    dt = 1.7 / n
    xy = poses[0, : n + 1, :2]
    # each step moves v dt along the heading before the step, and turns w dt
    chords = np.diff(xy, axis=0)
    assert np.allclose(np.hypot(*chords.T), v * dt)
    assert np.allclose(np.arctan2(chords[:, 1], chords[:, 0]), 0.3 + w * dt * np.arange(n))
    assert poses[0, n, 2] == pytest.approx(0.3 + w * 1.7)
    # equal chords turning by equal angles: the vertices lie on one circle, radius v dt / (2 sin(w dt / 2))
    radius = v * dt / (2 * math.sin(w * dt / 2))
    centre = xy[0] + radius * np.array([-math.sin(0.3 - w * dt / 2), math.cos(0.3 - w * dt / 2)])
    assert np.allclose(np.hypot(*(xy - centre).T), radius)


def _problem(costs: np.ndarray, path, goal) -> LocalProblem:
    return LocalProblem(CostView(costs, RES), np.asarray(path, float), np.asarray(goal, float))


def _score(critic: str, problem, twists, poses, steps, rotate=None, oscillation=None, **params):
    cfg = DWBConfig(critics=(critic,), **params)
    return score_all(cfg, problem, twists, poses, steps, rotate or RotateToGoalState(),
                     oscillation or OscillationTracker(cfg.Oscillation))  # fmt: skip


def _pose_rows(*trajectories) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    poses = np.array(trajectories, float)
    return np.zeros((len(poses), 2)), poses, np.full(len(poses), poses.shape[1] - 1)


def test_base_obstacle_scores_the_last_cost_and_refuses_lethal_inscribed_and_unknown_cells():
    costs = np.zeros((10, 10), np.uint8)
    costs[2, 5] = 100  # cell (row 2, col 5): x 0.25-0.30, y 0.10-0.15
    costs[5, 5], costs[6, 5], costs[7, 5] = 254, 253, 255
    at = (0.275, 0.125, 0.0)
    start = (0.025, 0.125, 0.0)
    twists, poses, steps = _pose_rows(
        [start, at], [start, (0.275, 0.275, 0.0)], [start, (0.275, 0.325, 0.0)], [start, (0.275, 0.375, 0.0)],
        [start, (0.6, 0.1, 0.0)],  # off the local costmap
    )  # fmt: skip
    total, legal, refused = _score("BaseObstacle", _problem(costs, [[0, 0]], [0, 0]), twists, poses, steps)
    assert legal.tolist() == [True, False, False, False, False] and refused == {"BaseObstacle": 4}
    assert total[0] == pytest.approx(100 * 0.02)
    # sum_scores: every pose, the last counted twice (the generator repeats it)
    params = {"BaseObstacle": DWBConfig().BaseObstacle.__class__(sum_scores=True)}
    total, _, _ = _score(
        "BaseObstacle", _problem(costs, [[0, 0]], [0, 0]), twists[:1], poses[:1], steps[:1], **params
    )
    assert total[0] == pytest.approx((100 + 100) * 0.02)


def test_path_dist_counts_manhattan_cells_to_the_path_scaled_by_half_the_resolution():
    costs = np.zeros((20, 20), np.uint8)
    path = np.column_stack((np.arange(0.025, 1.0, 0.05), np.full(20, 0.125)))  # row 2
    # a trajectory ending at row 5, col 8: three cells from the path's row
    twists, poses, steps = _pose_rows([(0.025, 0.125, 0.0), (0.425, 0.275, 0.0)])
    total, legal, _ = _score("PathDist", _problem(costs, path, path[-1]), twists, poses, steps)
    assert legal.all() and total[0] == pytest.approx(3 * 32.0 * RES * 0.5)
    # GoalDist: to the path's last cell on the local costmap, (row 2, col 19): 3 + 11 cells
    total, _, _ = _score("GoalDist", _problem(costs, path, path[-1]), twists, poses, steps)
    assert total[0] == pytest.approx(14 * 24.0 * RES * 0.5)


def test_the_align_critics_score_a_point_ahead_of_the_last_pose():
    costs = np.zeros((20, 20), np.uint8)
    path = np.column_stack((np.arange(0.025, 1.0, 0.05), np.full(20, 0.125)))
    # last pose at row 3, col 8 heading +y: the point 0.1 m ahead is at row 5 (3 cells off the path)
    twists, poses, steps = _pose_rows([(0.025, 0.125, 0.0), (0.425, 0.175, math.pi / 2)])
    total, _, _ = _score("PathAlign", _problem(costs, path, [5.0, 5.0]), twists, poses, steps)
    assert total[0] == pytest.approx(3 * 32.0 * RES * 0.5)
    # within forward_point_distance of the goal PathAlign has no say
    total, legal, _ = _score("PathAlign", _problem(costs, path, [0.05, 0.15]), twists, poses, steps)
    assert total[0] == 0.0 and legal.all()
    # GoalAlign: the path's last point moves 0.1 m on, from the robot towards the goal, off the
    # grid; the goal cell is then the last point still on it, col 18; the point ahead is at (5, 8)
    total, _, _ = _score("GoalAlign", _problem(costs, path, [5.0, 0.125]), twists, poses, steps)
    assert total[0] == pytest.approx((3 + 10) * 24.0 * RES * 0.5)


def test_rotate_to_goal_near_the_goal_wants_only_turning_towards_the_goal_heading():
    costs = np.zeros((20, 20), np.uint8)
    goal = np.array([0.5, 0.5])
    cfg = DWBConfig()
    state = RotateToGoalState()
    state.prepare(cfg, Pose2D(0.45, 0.5, 0.0), Twist2D(0.0, 0.0), goal, np.array([[0.45, 0.5], goal]), 1.0)
    assert state.in_window and state.rotating
    twists = np.array([[0.0, 0.5], [0.1, 0.5]])
    twists_, poses, steps = _pose_rows(
        [(0.45, 0.5, 0.0), (0.45, 0.5, 0.8)], [(0.45, 0.5, 0.0), (0.5, 0.5, 0.8)]
    )
    total, legal, refused = _score("RotateToGoal", _problem(costs, [goal], goal), twists, poses, steps, state)
    assert legal.tolist() == [True, False] and refused == {"RotateToGoal": 1}
    assert total[0] == pytest.approx(0.2 * 32.0)  # 0.2 rad short of the goal heading
    far = RotateToGoalState()
    far.prepare(cfg, Pose2D(0.0, 0.5, 0.0), Twist2D(0.2, 0.0), goal, np.array([[0.0, 0.5], goal]), 1.0)
    total, legal, _ = _score("RotateToGoal", _problem(costs, [goal], goal), twists, poses, steps, far)
    assert legal.all() and np.all(total == 0.0)


def test_oscillation_refuses_a_turn_back_until_the_robot_has_moved():
    tracker = OscillationTracker(DWBConfig().Oscillation)
    here = Pose2D(1.0, 1.0, 0.0)
    tracker.debrief(here, 0.0, 0.5, 0.0)
    tracker.debrief(here, 0.0, -0.5, 0.05)  # a flip: from now on only negative turns
    twists = np.array([[0.0, 0.5], [0.0, -0.5], [0.1, 0.0]])
    assert tracker.oscillating(twists).tolist() == [True, False, False]
    tracker.debrief(Pose2D(1.04, 1.0, 0.0), 0.0, -0.5, 0.1)  # 4 cm: not yet
    assert tracker.oscillating(twists).tolist() == [True, False, False]
    tracker.debrief(Pose2D(1.06, 1.0, 0.0), 0.0, -0.5, 0.15)  # 6 cm from where it flipped
    assert not tracker.oscillating(twists).any()


def _corridor(obstacle: bool = False) -> tuple[CostView, np.ndarray]:
    costs = np.zeros((60, 100), np.uint8)
    costs[0, :] = costs[-1, :] = 254
    if obstacle:
        costs[25:35, 13:15] = 254  # a box 0.3 m ahead of the robot, across the path
    return CostView(costs, 0.1), np.array([[0.5, 3.025], [9.5, 3.025]])


def test_a_straight_path_is_followed_at_full_speed_without_turning():
    view, path = _corridor()
    dwb = DWB(DWBConfig())
    dwb.set_costmap(view)
    dwb.set_path(path)
    command = dwb.compute_command(Pose2D(1.0, 3.025, 0.0), Twist2D(0.26, 0.0))
    # the fastest sample, or the one below it when both end on the same cells
    assert command.omega == 0.0 and command.v >= 0.26 * 18 / 19 - 1e-12
    assert dwb.refused == {}


def test_an_obstacle_ahead_refuses_the_straight_trajectories_and_the_command_avoids_it():
    view, path = _corridor(obstacle=True)
    dwb = DWB(DWBConfig())
    dwb.set_costmap(view)
    dwb.set_path(path)
    pose, velocity = Pose2D(1.0, 3.025, 0.0), Twist2D(0.26, 0.0)
    command = dwb.compute_command(pose, velocity)
    assert dwb.refused.get("BaseObstacle", 0) > 0
    poses, _ = generate_trajectories(dwb.config, pose, velocity, np.array([[command.v, command.omega]]))
    assert np.all(view.cost_at(poses[0, :, 0], poses[0, :, 1]) < 253)
    straight, _ = generate_trajectories(dwb.config, pose, velocity, np.array([[0.26, 0.0]]))
    assert np.any(view.cost_at(straight[0, :, 0], straight[0, :, 1]) == 254)  # what it did not take
    # the next attempts are the next best, then none
    second = dwb.compute_command(pose, velocity, attempt=1)
    assert (second.v, second.omega) != (command.v, command.omega)
    assert dwb.compute_command(pose, velocity, attempt=10**6) is None


def _wall_with_a_door() -> CostView:
    """A wall along y 2.0 to 2.1 from x 0 to 2.0, the door east of it (0.1 m cells)."""
    costs = np.zeros((40, 40), np.uint8)
    costs[20, :20] = 254
    costs[19, :21] = costs[21, :21] = 253  # its inscribed band
    costs[19:22, 20] = 253
    return CostView(costs, 0.1)


def test_a_local_goal_straight_across_a_wall_holds_dwb_where_it_stands():
    # Nav2's GoalDist and GoalAlign count Manhattan cells to the local goal straight through
    # obstacles (its MapGridQueue queues every cell), and no critic rewards progress along the
    # path: a path that doubles back through the door within prune_distance (2 m along it) ends
    # across the wall from the robot, and every trajectory along it ends farther from that end
    view = _wall_with_a_door()
    pose, velocity = Pose2D(1.7, 1.7, 0.0), Twist2D(0.0, 0.0)
    round_the_wall = np.array([[1.7, 1.7], [2.4, 1.7], [2.4, 2.4], [1.7, 2.4]])  # 2.1 m long
    dwb = DWB(DWBConfig())
    dwb.set_costmap(view)
    dwb.set_path(round_the_wall)
    assert dwb.compute_command(pose, velocity).v < 0.05  # it turns where it stands
    # the same robot with the path's first leg only drives off along it
    dwb = DWB(DWBConfig())
    dwb.set_costmap(view)
    dwb.set_path(round_the_wall[:2])
    assert dwb.compute_command(pose, velocity).v > 0.2
    # as does the whole path when the critics see less of it (1 m along: the local goal is
    # where the path turns north, ahead of the robot)
    dwb = DWB(DWBConfig(prune_distance=1.0))
    dwb.set_costmap(view)
    dwb.set_path(round_the_wall)
    assert dwb.compute_command(pose, velocity).v > 0.2


def test_the_critics_see_prune_distance_along_the_path_and_no_farther_than_the_local_costmap():
    u_turn = densify(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.4], [0.0, 0.4]]), 0.05)
    progress, local = plan_segment(u_turn, 0, Pose2D(0.0, 0.0, 0.0), 1.22)
    # 1.22 m along: the first leg and 0.2 m of the second (a cut 1.22 m from the robot would keep
    # all of the way back, whose points are within 1.08 m of it)
    assert progress == 0 and local[-1] == pytest.approx([1.0, 0.2])
    assert len(local) == 25  # 0.05 m apart, both ends in
    window = CostView(np.zeros((10, 10), np.uint8), 0.1, -0.5, -0.5)  # x up to 0.5
    _, local = plan_segment(u_turn, 0, Pose2D(0.0, 0.0, 0.0), 1.22, window)
    assert local[-1] == pytest.approx([0.45, 0.0])


def test_a_robot_on_a_lethal_cell_has_no_legal_trajectory():
    view, path = _corridor()
    dwb = DWB(DWBConfig())
    dwb.set_costmap(view)
    dwb.set_path(path)
    assert dwb.compute_command(Pose2D(1.0, 0.05, 0.0), Twist2D()) is None
    assert dwb.refused == {"BaseObstacle": 419}


def test_the_controllers_see_an_inscribed_band_of_the_robot_itself():
    costs = np.zeros((1, 8), np.uint8)
    costs[0, 0] = 254
    costs[0, 1:4] = 253  # the planning costmap's band, 0.3 m wide
    view = with_inscribed_radius(CostView(costs, 0.1), 0.186)
    # centre distances 0.1, 0.2, 0.3: only the first is within 0.186 m
    assert view.costs.tolist() == [[254, 253, 252, 252, 0, 0, 0, 0]]


def test_unknown_parameters_are_refused_with_the_closest_name():
    from tnapf_sim.errors import ConfigError
    from tnapf_sim.nav.config import NavConfig
    from tnapf_sim.nav.controllers import check_controller_params, controller_params

    nav = NavConfig(controller_plugin="dwb", controller_params={"vx_sample": 10})
    with pytest.raises(
        ConfigError, match=r"^navigation.controller_params.vx_sample: .*did you mean 'vx_samples'\?$"
    ):
        check_controller_params(nav)
    nav = NavConfig(controller_plugin="dwb", controller_params={"PathDist.scal": 1.0})
    with pytest.raises(ConfigError, match=r"PathDist.scal: .*did you mean 'scale'\?$"):
        check_controller_params(nav)
    nav = NavConfig(
        controller_plugin="dwb", controller_params={"PathDist.scale": 3.0, "GoalDist": {"scale": 2.0}}
    )
    params = controller_params(DWBConfig, nav)
    assert params.PathDist.scale == 3.0 and params.GoalDist.scale == 2.0 and params.GoalAlign.scale == 24.0


@pytest.mark.parametrize("critic", ["PathDist", "GoalAlign"])
def test_an_unknown_aggregation_is_refused_naming_the_critic_and_the_choices(critic):
    from tnapf_sim.nav.config import NavConfig
    from tnapf_sim.nav.controllers import controller_params

    nav = NavConfig(controller_plugin="dwb", controller_params={f"{critic}.aggregation_type": "max"})
    with pytest.raises(ValueError) as err:
        controller_params(DWBConfig, nav)
    assert str(err.value).endswith(f"{critic}.aggregation_type must be one of last, sum, product, got 'max'")

"""Smooth post-processing: the time lower bound, the curves, and what the planner's post-processing guarantees
(never slower than the corner-blended path alone, within all limits, certified collision-free, the goal state
quickest by the lower bound)."""
import dataclasses

import numpy as np
import pytest
from ros_utils.transforms import invert, make_transform

import ur5_planner as up
from ur5_planner.smoothing import (bspline_curve, direct_curve, rest_to_rest_time, subdivide,
                                   time_lower_bound)

HOME = up.HOME_Q_RAD
GOAL_Q = np.array([2.4, -1.2, 1.2, 1.57, 1.57, 0.3])
POLYGON = np.array([[1.57, -1.57, 1.57, 1.57, 1.57, 0.0],
                    [2.20, -1.00, 1.20, 1.00, 1.57, 0.5],
                    [2.60, -0.40, 0.80, 0.90, 1.20, 1.2],
                    [2.70, -0.30, 0.70, 0.90, 1.10, 1.3]])


def test_rest_to_rest_time_bang_bang_and_trapezoid():
    # triangular: d <= v^2 / a
    assert rest_to_rest_time(1.0, np.pi, 1.0) == pytest.approx(2.0)
    assert rest_to_rest_time(np.pi, np.pi, 1.0) == pytest.approx(2 * np.sqrt(np.pi))
    # trapezoidal: d / v + v / a
    assert rest_to_rest_time(4.0, 1.0, 2.0) == pytest.approx(4.5)
    assert time_lower_bound(np.zeros(6), [0, 0, 0, 0, 0, -np.pi], np.pi, 1.0) == pytest.approx(3.5449, abs=1e-4)


@pytest.mark.parametrize("a_max", [1.0, 4.0])
def test_no_trajectory_beats_the_lower_bound(a_max):
    rng = np.random.default_rng(3)
    for _ in range(3):
        path = np.cumsum(rng.uniform(-0.8, 0.8, (4, 6)), axis=0)
        traj = up.time_parameterize_dense(bspline_curve(path, 2), np.pi, a_max, 0.001, 0.02)
        assert traj.within_limits(np.pi, a_max)
        assert traj.duration_s >= time_lower_bound(path[0], path[-1], np.pi, a_max) - 1e-6


def test_direct_curve_ends_and_end_tangent():
    u = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    straight = direct_curve(HOME, GOAL_Q, u, 0.0)
    np.testing.assert_allclose(straight[[0, -1]], [HOME, GOAL_Q])
    d = straight - HOME
    direction = (GOAL_Q - HOME) / np.linalg.norm(GOAL_Q - HOME)
    assert np.abs(d - np.outer(d @ direction, direction)).max() < 1e-12      # on the segment
    curve = direct_curve(HOME, GOAL_Q, u, 0.3)
    np.testing.assert_allclose(curve[[0, -1]], [HOME, GOAL_Q])
    tangent = (curve[-1] - curve[-2]) / np.linalg.norm(curve[-1] - curve[-2])
    assert tangent @ u > 0.999
    assert np.linalg.norm(np.diff(curve, axis=0), axis=1).max() < 0.02


def test_bspline_ends_tangents_and_subdivision():
    curve = bspline_curve(POLYGON, 1)
    np.testing.assert_allclose(curve[[0, -1]], POLYGON[[0, -1]])
    for end, edge in ((curve[1] - curve[0], POLYGON[1] - POLYGON[0]), (curve[-1] - curve[-2],
                                                                        POLYGON[-1] - POLYGON[-2])):
        assert end @ edge / (np.linalg.norm(end) * np.linalg.norm(edge)) > 0.999
    assert len(subdivide(POLYGON, 3)) == 3 * (len(POLYGON) - 1) + 1

    def distance_to_polygon(points):
        dense = up.timing.densify(POLYGON, 0.001)
        return max(np.min(np.linalg.norm(dense - p, axis=1)) for p in points[::10])
    # more pieces per edge: the curve hugs the polygon more closely
    assert distance_to_polygon(bspline_curve(POLYGON, 4)) < distance_to_polygon(bspline_curve(POLYGON, 1))
    with pytest.raises(up.InvalidInputError):
        bspline_curve(POLYGON[:, :5])


@pytest.fixture(scope="module")
def scene():
    s = up.PlanningScene.from_world()
    s.add_box("wall", make_transform((0.15, 0.75, 1.05)), (0.04, 0.25, 0.25))
    return s


def _planner(scene, **kw):
    return up.MotionPlanner(scene, up.PlannerConfig(seed=7, max_planning_time_s=2.0, log_level="error", **kw))


@pytest.mark.parametrize("name", ["RRTConnect", "PRM"])
def test_smoothing_never_slower_and_valid(scene, name):
    planner = _planner(scene)
    result = planner.plan(HOME, up.JointGoal(GOAL_Q), planner=name)
    assert result.success, result.message
    smooth = result.trajectory
    c = planner.config
    assert smooth.within_limits(c.max_velocity_rad_s, c.max_acceleration_rad_s2)
    assert planner.within_joint_limits(smooth.q_rad)
    assert planner.trajectory_is_valid(smooth)
    np.testing.assert_allclose(smooth.q_rad[[0, -1]], [HOME, GOAL_Q], atol=1e-9)
    assert smooth.duration_s >= time_lower_bound(HOME, GOAL_Q, c.max_velocity_rad_s, c.max_acceleration_rad_s2)
    plain = _planner(scene, smoothing=False)
    plain.parameterize(result, up.JointGoal(GOAL_Q))
    assert smooth.duration_s <= result.trajectory.duration_s + 1e-9


def test_pose_goal_trajectory_ends_at_the_quickest_goal_state(scene):
    """Without obstacles in the way, the direct curve to the goal state with the smallest lower bound wins, and its
    end satisfies the pose goal's tolerances."""
    planner = _planner(scene)
    world_T_tcp = make_transform((0.40, 1.05, 0.85))
    goal = up.PoseGoal(invert(scene.world_T_base) @ world_T_tcp)
    result = planner.plan(HOME, goal, planner="RRTConnect")
    assert result.success, result.message
    c = planner.config
    end = result.trajectory.q_rad[-1]
    error = invert(goal.base_T_tcp) @ planner.base_T_tcp(end)
    assert np.all(np.abs(error[:3, 3]) <= 0.0005 + 1e-9)
    assert np.degrees(np.arccos(np.clip(error[2, 2], -1, 1))) < np.degrees(0.0015)
    candidates = planner.goal_candidates(HOME, goal)
    bounds = [b for b, _ in candidates]
    assert bounds == sorted(bounds) and len(bounds) > 1
    assert result.trajectory.duration_s >= bounds[0] - 1e-9
    # The first goal state (smallest bound) with a free straight or curved direct motion: the winner is no slower
    # than the trajectory along that curve.
    first = None
    for _, q in candidates:
        u = planner.approach_direction(q)
        for pull in c.smoothing_pulls:
            curve = direct_curve(HOME, q, u if u is not None else np.zeros(6), pull if u is not None else 0.0)
            if planner.within_joint_limits(curve) and planner.check_path(curve):
                first = curve
                break
        if first is not None:
            break
    assert first is not None
    along = up.time_parameterize_dense(first, c.max_velocity_rad_s, c.max_acceleration_rad_s2, c.dt_s,
                                       c.smoothing_grid_rad)
    assert result.trajectory.duration_s <= along.duration_s + 1e-9
    reached = time_lower_bound(HOME, end, c.max_velocity_rad_s, c.max_acceleration_rad_s2)
    assert reached <= result.trajectory.duration_s + 1e-9


def test_config_rejects_bad_smoothing_settings():
    with pytest.raises(ValueError):
        up.PlannerConfig(smoothing_pulls=(-0.1,)).validate()
    with pytest.raises(ValueError):
        up.PlannerConfig(smoothing_subdivisions=(0,)).validate()
    with pytest.raises(ValueError):
        dataclasses.replace(up.PlannerConfig(), smoothing_grid_rad=0.0).validate()

"""The certified (clearance-based) motion check, goal yaw sampling, approach goals and corner-blended timing."""
import numpy as np
import pytest
from ros_utils.transforms import invert, make_transform

import ur5_planner as up

HOME = up.HOME_Q_RAD


@pytest.fixture(scope="module")
def cluttered():
    """The workcell, a bottle at pick location 1 and extra obstacles around the arm's reach."""
    scene = up.PlanningScene.from_world()
    scene.add_model("bottle1", "bottle", make_transform((0.40, 1.05, 0.75)))
    scene.add_box("shelf", make_transform((0.0, 1.0, 1.05)), (0.04, 0.30, 0.20))
    scene.add_sphere("ball", make_transform((0.70, 0.95, 1.15)), 0.06)
    scene.add_cylinder("post", make_transform((0.75, 1.25, 1.00)), 0.03, 0.50)
    assert scene.is_valid(HOME)
    planner = up.MotionPlanner(scene, up.PlannerConfig(seed=3, log_level="error"))
    return scene, planner


def _dense_free(scene, a, b, step_rad=0.001):
    n = int(np.ceil(np.linalg.norm(b - a) / step_rad)) + 1
    return bool(scene.check_batch(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)).all())


def _random_segments(scene, planner, rng, count, spread_rad=0.7, step_rad=0.4):
    segments = []
    while len(segments) < count:
        a = np.clip(HOME + rng.normal(0.0, spread_rad, 6), planner.q_min_rad, planner.q_max_rad)
        b = np.clip(a + rng.normal(0.0, step_rad, 6), planner.q_min_rad, planner.q_max_rad)
        if scene.is_valid(a) and scene.is_valid(b):
            segments.append((a, b))
    return segments


def test_certified_motions_are_never_in_collision(cluttered):
    scene, planner = cluttered
    rng = np.random.default_rng(11)
    certified = dense = both = 0
    for a, b in _random_segments(scene, planner, rng, 150, spread_rad=1.0, step_rad=0.6):
        ok = planner.check_motion(a, b)
        free = _dense_free(scene, a, b)
        assert not (ok and not free), f"certified a colliding motion {a.tolist()} -> {b.tolist()}"
        certified += ok
        dense += free
        both += ok and free
    # not vacuous: many motions collide, and most free ones are certified
    assert 15 <= 150 - dense and dense >= 50
    assert both >= 0.8 * dense


def test_thin_obstacle_between_discrete_samples_is_caught():
    scene = up.PlanningScene(config=up.SceneConfig(padding_m=0.0))
    planner = up.MotionPlanner(scene, up.PlannerConfig(log_level="error", motion_resolution_rad=0.05))
    a, b = HOME.copy(), HOME.copy()
    a[0], b[0] = 1.2, 1.9          # joint 1 sweeps the gripper sideways
    mid = HOME.copy()
    mid[0] = 1.55
    # a 2 mm cube where a finger tip passes: the discrete check (0.05 rad steps, ~3 cm at the tip) can step over it
    scene.add_box("grain", scene.link_poses(mid)["wsg50_tip_l"], (0.002, 0.002, 0.002))
    assert scene.is_valid(a) and scene.is_valid(b)
    assert not _dense_free(scene, a, b, step_rad=1e-4)
    assert not planner.check_motion(a, b)
    free, fraction, stats = scene.core.path_is_free(np.stack([a, b]), planner.core.certify_floor())
    assert not free and 0.0 <= fraction < 0.5 and stats.states > 2


def test_clearance_is_positive_exactly_when_valid(cluttered):
    scene, _ = cluttered
    rng = np.random.default_rng(5)
    for q in HOME + rng.normal(0.0, 0.8, (60, 6)):
        assert (scene.core.clearance(q) > 0.0) == scene.is_valid(q)


def test_motion_bounds_follow_the_kinematic_tree(cluttered):
    scene, _ = cluttered
    owners, bounds = scene.core.body_motion_bounds()
    rows = dict(zip(owners, bounds))
    assert np.all(bounds >= 0.0)
    assert not rows["table"].any() and not rows["link0"].any()          # static, and the base
    assert rows["link1"][0] > 0 and not rows["link1"][1:].any()          # only joint 1 moves link1
    assert np.all(rows["wsg50_tip_l"] > 0)                               # every joint moves the fingers
    # farther from the base, faster per radian of joint 1
    assert rows["wsg50_tip_l"][0] > rows["link3"][0] > rows["link2"][0]


def test_certified_paths_are_free_between_waypoints(cluttered):
    scene, planner = cluttered
    rng = np.random.default_rng(8)
    certified = 0
    for a, b in _random_segments(scene, planner, rng, 30):
        c = np.clip(b + rng.normal(0.0, 0.3, 6), planner.q_min_rad, planner.q_max_rad)
        if planner.check_path(np.stack([a, b, c])):
            certified += 1
            assert _dense_free(scene, a, b) and _dense_free(scene, b, c)
    assert certified >= 5


def _goal(scene, xyz=(0.40, 1.05, 0.85)):
    return up.PoseGoal(invert(scene.world_T_base) @ make_transform(xyz))


@pytest.fixture(scope="module")
def workcell():
    """The experiment's scene: the workcell and the bottle at pick location 1 (side grasp at z 0.85)."""
    scene = up.PlanningScene.from_world()
    scene.add_model("bottle1", "bottle", make_transform((0.40, 1.05, 0.75)))
    return scene, up.MotionPlanner(scene, up.PlannerConfig(seed=3, log_level="error"))


def _yaw_in_goal(planner, goal, q):
    error = invert(goal.base_T_tcp) @ planner.base_T_tcp(q)
    return error, np.arctan2(error[1, 0], error[0, 0])


def test_goal_states_are_valid_in_tolerance_and_ranked(workcell):
    scene, planner = workcell
    goal = _goal(scene)
    speed = np.full(6, np.pi)
    states = np.asarray(planner.core.goal_states(goal.to_core(), HOME, speed, 73))
    assert len(states) > 5
    ranks = np.abs(states - HOME).max(axis=1) / np.pi + 1e-3 * np.linalg.norm(states - HOME, axis=1)
    assert np.all(np.diff(ranks) >= -1e-12)
    yaws = []
    for q in states:
        assert scene.is_valid(q)
        error, yaw = _yaw_in_goal(planner, goal, q)
        assert np.all(np.abs(error[:3, 3]) <= 0.0005 + 1e-9)
        assert np.arccos(np.clip(error[2, 2], -1.0, 1.0)) < 0.0015
        yaws.append(yaw)
    assert np.ptp(yaws) > np.radians(90)     # the free yaw is explored, not one approach direction


def test_goal_region_samples_start_with_the_best_and_cover_the_yaw(workcell):
    scene, planner = workcell
    goal = _goal(scene)
    settings = planner._settings("RRTConnect", None, None, None)   # pylint: disable=protected-access
    samples = np.asarray(planner.core.sample_goal_states(goal.to_core(), HOME, settings, 120, 4))
    again = np.asarray(planner.core.sample_goal_states(goal.to_core(), HOME, settings, 120, 4))
    np.testing.assert_array_equal(samples, again)                   # seeded
    best = np.asarray(planner.core.goal_states(goal.to_core(), HOME, np.full(6, np.pi), 73))
    np.testing.assert_allclose(samples[:3], best[:3])               # the quickest goals first
    yaws = np.array([_yaw_in_goal(planner, goal, q)[1] for q in samples if scene.is_valid(q)])
    assert len(yaws) > 100
    # the samples cover the yaws the grid finds collision-free, not only those near the best goal
    grid = np.array([_yaw_in_goal(planner, goal, q)[1] for q in best])
    hist_grid, edges = np.histogram(grid, bins=12, range=(-np.pi, np.pi))
    hist_samples, _ = np.histogram(yaws, bins=edges)
    assert np.count_nonzero(hist_samples[hist_grid > 0]) >= 0.75 * np.count_nonzero(hist_grid)


def test_approach_goal_plan_reaches_the_pose_and_is_certified(cluttered):
    scene, _ = cluttered
    planner = up.MotionPlanner(scene, up.PlannerConfig(seed=1, log_level="error", goal_approach_m=0.1,
                                                       max_planning_time_s=2.0))
    goal = _goal(scene)
    result = planner.plan(HOME, goal, planner="RRTConnect")
    assert result.success, result.message
    assert result.goal_time_s > 0 and result.query_time_s >= result.planning_time_s
    error = invert(goal.base_T_tcp) @ planner.base_T_tcp(result.path_q_rad[-1])
    assert np.all(np.abs(error[:3, 3]) <= 0.0005 + 1e-9)
    assert planner.check_path(result.path_q_rad)
    assert planner.check_path(result.trajectory.q_rad)
    assert result.trajectory.within_limits(np.pi, planner.config.max_acceleration_rad_s2)


def test_blended_corners_stay_near_the_path_and_time_within_limits():
    path = np.array([[0.0] * 6, [1.0, 0, 0, 0, 0, 0], [1.0, 1.0, 0, 0, 0, 0]])
    dense = up.blend_corners(path, [0.2], spacing_rad=0.01)
    np.testing.assert_allclose(dense[[0, -1]], path[[0, -1]])
    assert np.linalg.norm(np.diff(dense, axis=0), axis=1).max() <= 0.01 + 1e-12
    # the corner is cut by at most the blend radius, and the blend passes within r/2 of it
    corner_distance = np.linalg.norm(dense - path[1], axis=1).min()
    assert 0.0 < corner_distance <= 0.1 + 1e-9
    traj = up.time_parameterize_dense(dense, np.pi, 1.0, dt_s=0.001)
    assert traj.within_limits(np.pi, 1.0)
    assert traj.duration_s < up.linear_trajectory(path, np.pi, 1.0).duration_s
    # a shallow corner costs almost nothing once blended: close to the straight path's time
    shallow = np.array([[0.0] * 6, [1.0, 0.1, 0, 0, 0, 0], [2.0, 0.0, 0, 0, 0, 0]])
    blended = up.time_parameterize_dense(up.blend_corners(shallow, [0.5]), np.pi, 1.0)
    straight = up.linear_trajectory(shallow[[0, 2]], np.pi, 1.0)
    assert blended.duration_s < 1.1 * straight.duration_s < up.linear_trajectory(shallow, np.pi, 1.0).duration_s
    with pytest.raises(up.InvalidInputError):
        up.blend_corners(path, [0.1, 0.2])

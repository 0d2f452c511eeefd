"""Planning on a small scene, bad inputs and their statuses, roadmap reuse and invalidation."""
import numpy as np
import pytest
from ros_utils.transforms import invert, make_transform

import ur5_planner as up

HOME = up.HOME_Q_RAD
GOAL_Q = np.array([2.4, -1.2, 1.2, 1.57, 1.57, 0.3])


@pytest.fixture(scope="module")
def scene():
    s = up.PlanningScene.from_world()
    # a wall between home and the goal (joint 1 sweeps through it)
    s.add_box("wall", make_transform((0.15, 0.75, 1.05)), (0.04, 0.25, 0.25))
    return s


@pytest.fixture(scope="module")
def planner(scene):
    return up.MotionPlanner(scene, up.PlannerConfig(seed=7, max_planning_time_s=2.0, log_level="error"))


def _valid_path(planner, path):
    return all(planner.check_motion(a, b) for a, b in zip(path[:-1], path[1:]))


@pytest.mark.parametrize("name", ["RRTConnect", "PRM", "SBL"])
def test_joint_goal_plans_are_collision_free_and_within_limits(planner, scene, name):
    assert scene.is_valid(GOAL_Q)
    result = planner.plan(HOME, up.JointGoal(GOAL_Q), planner=name)
    assert result.status == up.PlanStatus.EXACT, result.message
    np.testing.assert_allclose(result.path_q_rad[0], HOME)
    np.testing.assert_allclose(result.path_q_rad[-1], GOAL_Q, atol=1e-9)
    assert _valid_path(planner, result.path_q_rad)
    traj = result.trajectory
    assert traj.within_limits(np.pi, planner.config.max_acceleration_rad_s2)
    assert np.all(np.diff(traj.t_s) > 0) and traj.t_s[0] == 0.0
    np.testing.assert_allclose(traj.q_rad[[0, -1]], [HOME, GOAL_Q], atol=1e-6)
    assert np.abs(traj.qd_rad_s[[0, -1]]).max() < 1e-6
    assert planner.trajectory_is_valid(traj)


def test_pose_goal_reaches_the_pose_within_tolerance(planner, scene):
    world_T_tcp = make_transform((0.40, 1.05, 0.85))     # pick location 1 + side-grasp offset
    goal = up.PoseGoal(invert(scene.world_T_base) @ world_T_tcp)
    result = planner.plan(HOME, goal, planner="RRTConnect")
    assert result.status == up.PlanStatus.EXACT, result.message
    reached = planner.base_T_tcp(result.path_q_rad[-1])
    error = invert(goal.base_T_tcp) @ reached
    assert np.all(np.abs(error[:3, 3]) <= 0.0005 + 1e-9)
    # roll and pitch within 0.001 rad: the TCP z axis stays vertical
    assert np.degrees(np.arccos(np.clip(error[2, 2], -1, 1))) < np.degrees(0.0015)


def test_unknown_planner_lists_the_valid_names(planner):
    with pytest.raises(up.UnknownPlannerError, match="RRTConnect"):
        planner.plan(HOME, up.JointGoal(GOAL_Q), planner="RRTFast")
    with pytest.raises(ValueError):
        up.PlannerConfig(planner="nope").validate()


def test_one_registry_answers_every_name_check(scene):
    names = up.planner_names()
    assert names[:4] == ["PRM", "LazyPRM", "PRMstar", "LazyPRMstar"] and len(set(names)) == len(names)
    assert [n for n in names if up.is_roadmap_planner(n)] == ["PRM", "LazyPRM", "PRMstar", "LazyPRMstar"]
    for check in (up.check_planner, up.is_roadmap_planner, up.planner_params,
                  lambda n: up.PlannerConfig(planner=n).validate()):
        with pytest.raises(up.UnknownPlannerError, match="valid planners: .*BITstar"):
            check("RRTFast")
    up.check_planner("BITstar")
    from ur5_planner import _core
    scene_planner = _core.MotionPlanner(scene.core, scene.robot.q_min_rad, scene.robot.q_max_rad, "ee", "tcp", 0.01)
    with pytest.raises(ValueError, match="unknown planner 'RRTFast'; valid planners: PRM, LazyPRM"):
        scene_planner.plan_to_joints(HOME, GOAL_Q, "RRTFast", _core.PlannerSettings())   # the C++ entry checks too


def test_unknown_planner_parameter_is_an_error(scene):
    config = up.PlannerConfig(planner_params={"PRM": {"no_such_param": 3}}, log_level="error")
    with pytest.raises(up.InvalidInputError, match="max_nearest_neighbors"):
        up.MotionPlanner(scene, config).plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")


def test_start_in_collision_names_the_pair(planner):
    start = HOME.copy()
    start[1] = 0.3          # forearm in the table
    result = planner.plan(start, up.JointGoal(GOAL_Q))
    assert result.status == up.PlanStatus.INVALID_START
    assert "table" in result.message and result.start_contacts


def test_nan_and_bad_shapes_raise(planner):
    with pytest.raises(up.InvalidInputError):
        planner.plan(np.full(6, np.nan), up.JointGoal(GOAL_Q))
    with pytest.raises(up.InvalidInputError):
        planner.plan(HOME, up.JointGoal([0.0] * 5))
    with pytest.raises(up.InvalidInputError):
        planner.plan(HOME, up.JointGoal(GOAL_Q), max_planning_time_s=-1.0)


def test_goal_in_collision_or_out_of_limits_is_invalid_goal(planner):
    q = HOME.copy()
    q[1] = 0.3
    assert planner.plan(HOME, up.JointGoal(q)).status == up.PlanStatus.INVALID_GOAL
    q = HOME.copy()
    q[2] = 3.5
    assert planner.plan(HOME, up.JointGoal(q)).status == up.PlanStatus.INVALID_GOAL


@pytest.mark.parametrize("offset_rad", [0.0, 1e-9, 1e-7])
@pytest.mark.parametrize("kind", ["joint", "pose"])
def test_a_goal_equal_to_the_start_is_a_stationary_trajectory(planner, kind, offset_rad):
    """Was InvalidInputError("bspline_curve ... shape (1, 6)"): now EXACT with two samples at the start, at rest."""
    goal = up.JointGoal(HOME + offset_rad) if kind == "joint" else up.PoseGoal(planner.base_T_tcp(HOME + offset_rad))
    result = planner.plan(HOME, goal)
    assert result.status == up.PlanStatus.EXACT and result.success, result.message
    assert "the goal is the start" in result.message
    t = result.trajectory
    assert t.method == "stationary" and len(t.t_s) == 2 and t.duration_s > 0
    np.testing.assert_allclose(t.q_rad, [HOME, HOME], atol=1e-6)
    assert not np.any(t.qd_rad_s) and not np.any(t.qdd_rad_s2)
    assert planner.trajectory_is_valid(t)


def test_a_goal_just_beyond_the_start_tolerance_is_planned_as_a_motion(planner):
    goal = HOME + 1e-4
    result = planner.plan(HOME, up.JointGoal(goal))
    assert result.success and result.trajectory.method != "stationary", result.message
    np.testing.assert_allclose(result.trajectory.q_rad[-1], goal, atol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    (dict(max_planning_time_s=61.0), r"\(0, 60\]"), (dict(max_planning_time_s=float("nan")), r"\(0, 60\]"),
    (dict(max_planning_time_s=-1.0), r"\(0, 60\]"), (dict(planning_attempts=0), r"\[1, 64\]"),
    (dict(planning_attempts=1000), r"\[1, 64\]")])
def test_a_planning_budget_outside_its_range_is_refused(planner, kwargs, match):
    with pytest.raises(up.InvalidInputError, match=match):
        planner.plan(HOME, up.JointGoal(GOAL_Q), **kwargs)


def test_unreachable_pose_fails_cleanly(planner, scene):
    far = up.PoseGoal(invert(scene.world_T_base) @ make_transform((2.5, 0.5, 1.0)))
    result = planner.plan(HOME, far, max_planning_time_s=0.2)
    assert result.status == up.PlanStatus.INVALID_GOAL and "unreachable" in result.message
    assert result.planning_time_s <= 10 * 0.2          # within its budget; 10x slack for a loaded machine


def test_roadmap_is_reused_and_invalidated_on_scene_change():
    scene = up.PlanningScene.from_world()
    planner = up.MotionPlanner(scene, up.PlannerConfig(max_planning_time_s=2.0, log_level="error"))
    first = planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")
    second = planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")
    assert first.success and second.success
    assert not first.roadmap_reused and second.roadmap_reused
    assert second.roadmap_vertices >= first.roadmap_vertices
    assert _valid_path(planner, second.path_q_rad)
    # any scene change drops the roadmap; the new plan avoids the new obstacle
    scene.add_box("wall", make_transform((0.15, 0.75, 1.05)), (0.04, 0.25, 0.25))
    third = planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")
    assert third.success and not third.roadmap_reused
    assert _valid_path(planner, third.path_q_rad)
    off = planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM", reuse_roadmap=False)
    assert off.success and not off.roadmap_reused


def test_every_planner_name_constructs(scene):
    assert {"PRM", "LazyPRM", "PRMstar", "SBL", "RRT", "RRTConnect", "RRTstar", "EST", "KPIECE1",
            "BITstar"} <= set(up.planner_names())
    for name in up.planner_names():
        assert isinstance(up.planner_params(name), dict)


def test_seeded_plans_repeat_whatever_was_planned_before(scene):
    """seed_plans (issue 17): the plans after it depend on the seed and the requests since, not on the process's
    earlier plans (OMPL's seed generator is process-wide, the goal sampler's seed counts pose goals) nor on the
    machine's load (a seeded PRM grows its roadmap by milestone counts in one thread, seeded_prm.hpp)."""
    world_T_tcp = make_transform((0.40, 1.05, 0.85))
    goal = up.PoseGoal(invert(scene.world_T_base) @ world_T_tcp, (0.002, 0.002, 0.002), (0.01, 0.01, 0.3))

    def seeded_plans(planner):
        planner.seed_plans(11)
        return [planner.plan(HOME, goal, planner="RRTConnect").path_q_rad,
                planner.plan(HOME, up.JointGoal(GOAL_Q), planner="RRTConnect").path_q_rad,
                planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM").path_q_rad,     # grown in batches
                planner.plan(HOME, goal, planner="PRM").path_q_rad]                    # on the same roadmap

    fresh = up.MotionPlanner(scene, up.PlannerConfig(max_planning_time_s=2.0, log_level="error"))
    first = seeded_plans(fresh)
    used = up.MotionPlanner(scene, up.PlannerConfig(max_planning_time_s=2.0, log_level="error"))
    for _ in range(3):                                   # a history: other plans, other draws
        used.plan(HOME, goal, planner="RRTConnect")
        used.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")
    again = seeded_plans(used)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)


def test_a_seeded_plan_ends_on_its_work_budget_at_the_same_place(scene):
    """max_planning_iterations (issue 17): a plan that runs out of work stops after exactly that many planner
    iterations, with the same roadmap and the same outcome on every run, whatever the time limit and the load;
    the iterations of an unbudgeted plan are counted too."""
    BUDGET = 20                                          # under the first batch's 32 milestones

    def budgeted(time_s):
        planner = up.MotionPlanner(scene, up.PlannerConfig(max_planning_time_s=time_s, log_level="error",
                                                           max_planning_iterations=BUDGET))
        planner.seed_plans(5)
        return planner.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM")

    first, again = budgeted(30.0), budgeted(60.0)
    assert first.iterations == again.iterations == BUDGET
    assert first.status == again.status and first.roadmap_vertices == again.roadmap_vertices > 0
    np.testing.assert_array_equal(first.path_q_rad, again.path_q_rad)
    free = up.MotionPlanner(scene, up.PlannerConfig(max_planning_time_s=2.0, log_level="error"))
    free.seed_plans(5)
    assert free.plan(HOME, up.JointGoal(GOAL_Q), planner="PRM").iterations > BUDGET   # the budget cut it short
    with pytest.raises(ValueError, match=r"max_planning_iterations must be in \[0, 2\*\*32\)"):
        up.PlannerConfig(max_planning_iterations=-1).validate()

"""Reachability (report eq. 10) and eq. (12) on the workcell: deterministic counts."""
import numpy as np
import pytest
from ros_utils.transforms import invert, make_transform, rot_z

import ur5_planner as up

BOTTLE = make_transform((0.5, 1.0, 0.75))


@pytest.fixture(scope="module")
def planner():
    scene = up.PlanningScene.from_world(config=up.SceneConfig(padding_m=0.0), exclude=("coffecan1", "mug1", "crate1"))
    scene.add_model("bottle", "bottle", BOTTLE)
    return up.MotionPlanner(scene, up.PlannerConfig(log_level="error"))


def test_get_tcp_given_pose_is_eq_12():
    world_T_base = make_transform((0.4, 0.55, 0.74), rpy=(0, 0, 0.3))
    world_T_obj = make_transform((0.4, 1.05, 0.75), rpy=(0, 0, 0.7))
    base_T_tcp = up.get_tcp_given_pose(world_T_obj, up.T_SIDE, world_T_base)
    np.testing.assert_allclose(world_T_base @ base_T_tcp, world_T_obj @ up.T_SIDE, atol=1e-12)
    with pytest.raises(up.InvalidInputError):
        up.get_tcp_given_pose(np.full((4, 4), np.nan), up.T_SIDE, world_T_base)


def test_ik_solutions_reach_the_pose(planner):
    base_T_tcp = up.get_tcp_given_pose(BOTTLE @ rot_z(0.4), up.T_TOP, planner.scene.world_T_base)
    solutions = planner.ik(base_T_tcp)
    assert 1 <= len(solutions) <= 8
    for q in solutions:
        np.testing.assert_allclose(planner.base_T_tcp(q), base_T_tcp, atol=1e-9)


def test_side_grasp_score_at_the_table_centre_matches_the_original(planner):
    # spec 6.5: 362 collision-free solutions (181 yaw samples x 2) with the base at (0.4, 0.6)
    scores, totals = up.reachability_grid(planner, BOTTLE, up.T_SIDE, [0.4], [0.6], 0.74, yaw_samples=181)
    assert scores[0, 0] == 362
    assert totals[0, 0] == 8 * 181
    # the scene's base pose is restored
    np.testing.assert_allclose(planner.scene.world_T_base[:3, 3], (0.40, 0.55, 0.74))


def test_base_under_the_bottle_scores_zero(planner):
    scores, _ = up.reachability_grid(planner, BOTTLE, up.T_SIDE, [0.5], [1.0], 0.74, yaw_samples=19)
    assert scores[0, 0] == 0

"""The place and the grasp choice (rovi_system.pipeline): the sag-compensated descent, the shorter slide-in where
the long one is infeasible, the face whose lift has an upright carry, and the reachable pick area (no physics)."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_system.pipeline import MotionConfig
from rovi_system.pipeline.config import load_pipeline_config
from rovi_system.pipeline.grasp import grasp_candidates
from rovi_system.pipeline.motion import MotionGenerator
from rovi_system.pipeline.status import Fallback, Feasibility
from rovi_system.pipeline.workcell import JointTrajectorySamples

BASE = tf.make_transform((0.40, 0.55, 0.74))


def test_offset_is_phased_in_smoothly_and_then_held():
    t = np.linspace(0.01, 1.0, 100)
    q = np.outer(t, np.ones(6))
    traj = JointTrajectorySamples(t, q, np.ones((100, 6)), np.zeros((100, 6)))
    offset = np.array([0.0, 0.01, -0.02, 0.03, 0.0, 0.005])
    out = MotionGenerator.offset_trajectory(traj, offset, 0.5)
    assert np.allclose(out.q_rad[-1] - q[-1], offset)             # fully applied at the end
    assert np.allclose(out.q_rad[t >= 0.5] - q[t >= 0.5], offset)  # from half way on
    assert np.abs(out.q_rad[0] - q[0]).max() < 2e-3 * np.abs(offset).max()   # starts where the arm is
    steps = np.abs(np.diff(out.q_rad - q, axis=0)).max()
    assert steps < 0.05 * np.abs(offset).max()                    # no jump in the command
    dq = np.gradient(out.q_rad - q, t, axis=0)                    # the velocities include the ramp's
    assert np.allclose(out.qd_rad_s - 1.0, dq, atol=0.02 * np.abs(offset).max() / 0.5 * 6)
    assert MotionGenerator.offset_trajectory(traj, np.zeros(6), 0.5) is traj


def test_place_config_defaults_set_the_carton_down_level_and_open_gently():
    config = load_pipeline_config()
    m = config.motion
    assert m.place_sag_compensation and 0.0 <= m.place_height_m <= 0.002
    assert m.place_roll_margin_rad <= 0.005 and m.line_limit_margin_rad < m.place_roll_margin_rad
    assert 0 < m.release_effort_n < 10.0 and m.retreat_goal_tolerance_rad >= 0.02
    assert config.grasp("milk").pre_pick_alternatives_m and min(config.grasp("milk").pre_pick_alternatives_m) >= 0.07


class _Workcell:
    """Just enough of a Workcell for the planning-only helpers."""

    def joint_positions(self):
        return np.array([1.57, -1.57, 1.57, 1.57, 1.57, 0.0])

    def world_T_base(self):
        return BASE


@pytest.fixture(scope="module")
def pipeline():
    from rovi_system.pipeline.pick_and_place import PickAndPlace
    from rovi_system.pipeline.perception import make_estimator
    from rovi_system.pipeline.scene import scene_from_scenario
    from rovi_system.scenario import load_scenario
    from rovi_system.pipeline.config import package_dir
    config = load_pipeline_config()
    pp = PickAndPlace(_Workcell(), config, estimator=make_estimator("ground_truth", {}, []))
    scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"))
    pp.motion.set_layout(scene)
    return pp, scene


def _grasps(pp, scene, x, y, yaw):
    world_T_obj = tf.make_transform((x, y, 0.75)) @ tf.rot_z(yaw)
    pp.motion.add_object(scene.object_name, scene.object_model, world_T_obj)
    return grasp_candidates(world_T_obj, pp.config.grasp("milk"), pp.config.motion, BASE)


def test_shorter_slide_in_where_the_long_one_passes_a_singularity(pipeline):
    pp, scene = pipeline
    # measured (pick_area): the face across the base direction at (0.55, 0.96), yaw 0: the 0.12 m slide-in's IK
    # jumps branch ("joint 2 moves at 22 rad/s"); the 0.08 m one is feasible
    grasps = _grasps(pp, scene, 0.55, 0.96, 0.0)
    found = [pp.reachable_grasp(g, "milk", _Workcell().joint_positions()) for g in grasps]
    used = [g for g, q, _ in found if q is not None]
    assert used, [why for _, _, why in found]
    d = [float(np.linalg.norm(g.pre_pick[:3, 3] - g.grasp[:3, 3])) for g in used]
    assert any(abs(v - 0.08) < 1e-9 for v in d)
    for g, q, _ in found:
        if q is not None:
            assert np.allclose(pp.motion.planner.base_T_tcp(q), pp.motion.base_T_tcp(g.pre_pick), atol=1e-6)


def test_task_plan_prefers_a_face_with_an_upright_carry_and_leaves_the_scene_as_it_was(pipeline):
    pp, scene = pipeline
    world_T_obj = tf.make_transform((0.40, 1.05, 0.75)) @ tf.rot_z(math.radians(35.0))
    plan = pp.plan_task(scene, world_T_obj, _Workcell().joint_positions())
    assert plan.feasible and plan.code == Feasibility.FEASIBLE, plan.reason
    assert plan.carry_kind == "upright" and plan.carry.success and "upright carry" in plan.reason
    assert Fallback.ROLL_OVER_CARRY not in plan.fallbacks and plan.lift_m == pp.config.motion.lift_m
    # the plan's joint states chain up: pre-pick -> grasp -> lift -> carry (from the lift) -> pre-place
    assert np.allclose(pp.motion.planner.base_T_tcp(plan.q_pre_pick), pp.motion.base_T_tcp(plan.grasp.pre_pick),
                       atol=1e-6)
    assert np.allclose(plan.carry.trajectory.q_rad[0], plan.q_lift, atol=0.01)     # resampled: t > 0
    assert np.allclose(plan.carry.trajectory.q_rad[-1], plan.q_pre_place)
    upright = tf.make_transform(world_T_obj[:3, 3]) @ tf.rot_z(tf.yaw_of(world_T_obj))
    assert np.allclose(pp.motion.scene.object_pose(scene.object_name), upright)
    assert scene.object_name not in pp.motion.scene.attached_objects()

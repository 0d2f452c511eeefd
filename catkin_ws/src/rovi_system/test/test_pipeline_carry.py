"""The carry of the held object (rovi_system.pipeline.motion): joint-space paths that never turn it about the jaw
axis and keep it upright, on the planner's kinematics, in an empty scene and in the standard workcell (no sim)."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_system.pipeline import MotionConfig, place_at_yaw
from rovi_system.pipeline.grasp import side_tcp_rotation
from rovi_system.pipeline.motion import MotionGenerator

BASE = tf.make_transform((0.40, 0.55, 0.74))
LIFT_Q = np.array([2.02, -1.528, 2.095, -0.567, 2.02, 0.0])     # the lift above pick location 0: s = q2+q3+q4 = 0


@pytest.fixture(scope="module")
def motion():
    return MotionGenerator({"seed": 1, "log_level": "error"}, MotionConfig(), BASE)


def upright_states(rng, n):
    Q = rng.uniform(-2.5, 2.5, (n, 6))
    Q[:, 3] = -(Q[:, 1] + Q[:, 2])
    Q[:, 5] = 0.0
    return Q


def test_tool_is_upright_when_s_and_q6_are_multiples_of_pi(motion):
    rng = np.random.default_rng(3)
    Q = upright_states(rng, 50)
    assert motion.max_tilt_rad(Q) < 1e-6
    flipped = Q.copy()
    flipped[:, 3] += math.pi                     # s = pi and q6 = pi: upright again
    flipped[:, 5] = math.pi
    assert motion.max_tilt_rad(flipped) < 1e-6
    tilted = Q.copy()
    tilted[:, 5] = 0.3                           # q6 rolls the tool about its horizontal approach axis
    assert motion.max_tilt_rad(tilted) == pytest.approx(0.3, abs=1e-6)


def test_jaw_axis_rotation_counts_only_turns_about_the_jaw_axis(motion):
    yaw = np.linspace(0, 1, 2)[:, None] * np.array([1.0, 0, 0, 0, 1.0, 0]) + LIFT_Q   # q1, q5: about the vertical
    assert motion.jaw_axis_rotation_rad(np.linspace(yaw[0], yaw[1], 50)) < 1e-6
    q = LIFT_Q.copy()
    roll = np.array([q, q + [0, 0, 0, 0, 0, 0.5]])    # q6 turns about the approach axis
    assert motion.jaw_axis_rotation_rad(np.linspace(roll[0], roll[1], 50)) < 1e-6
    # at the lift the jaw axis is 26 deg off the joint-4 axis: q4 turns the tool mostly about the jaw axis
    swing = np.linspace(q, q + [0, 0, 0, 0.4, 0, 0], 50)
    assert motion.jaw_axis_rotation_rad(swing) == pytest.approx(0.4 * math.cos(math.atan2(0.434, 0.901)), abs=2e-3)


def test_roll_q5_turns_the_approach_axis_onto_the_joint_2_axis(motion):
    q5s = motion._roll_q5(LIFT_Q)
    assert q5s and all(-math.pi <= v <= math.pi for v in q5s)
    q = LIFT_Q.copy()
    q[4] = q5s[0]
    sweep = np.linspace(q, q + [0, 0.3, -1.0, 0.2, 0, 0], 80)   # q2, q3, q4 now roll the tool about its approach
    assert motion.jaw_axis_rotation_rad(sweep) < 1e-6


def test_upright_carry_in_an_empty_scene_stays_upright(motion):
    world_T_tcp = tf.make_transform((0.75, 0.75, 1.0), R=side_tcp_rotation(0.3))
    result = motion.upright_carry(LIFT_Q, world_T_tcp)
    assert result.success, result.message
    Q = result.trajectory.q_rad
    assert motion.max_tilt_rad(Q) <= MotionConfig().carry_max_tilt_rad
    assert motion.jaw_axis_rotation_rad(Q) <= MotionConfig().carry_max_jaw_rotation_rad
    end = BASE @ motion.planner.base_T_tcp(Q[-1])
    assert np.allclose(end[:3, 3], world_T_tcp[:3, 3], atol=1e-6)
    assert np.allclose(end[:3, :3], world_T_tcp[:3, :3], atol=1e-6)
    assert np.all(np.diff(result.trajectory.t_s) > 0)


def test_reconfiguring_carry_to_the_place_pad_over_the_shoulder(motion):
    """The place pad (0.70, 0.10) next to the crate: reachable only reaching back over the shoulder, s differs by
    pi from the pick's, and the reconfiguring carry keeps the object upright all the way (no roll-over)."""
    from rovi_system.pipeline.scene import standard_obstacles, SceneSetup
    scene = SceneSetup("milk1", "milk", None, standard_obstacles(), (0.70, 0.10))
    motion.set_layout(scene)
    try:
        tcp_T_obj = tf.make_transform((0, 0, 0.10)) @ np.diag([-1.0, 1.0, -1.0, 1.0])   # TCP z down, 0.10 up
        tcp_T_obj = tf.invert(tcp_T_obj)
        found = None
        for yaw in np.radians([-131.3, -146.3, -116.3]):
            for roll in (0.0, 0.015, -0.015):
                plan = place_at_yaw((0.70, 0.10), yaw, tcp_T_obj, motion.motion, roll)
                result = motion.upright_carry(LIFT_Q, plan.pre_place, allow_roll_over=False,
                                              accept_end=lambda q, p=plan: motion._lines_from(q, [p.place, p.retreat]))
                if result.success:
                    found = result
                    break
            if found:
                break
        assert found is not None
        Q = found.trajectory.q_rad
        assert abs(Q[-1][1:4].sum() - LIFT_Q[1:4].sum()) == pytest.approx(math.pi, abs=0.1)
        assert motion.max_tilt_rad(Q) <= 0.05 and motion.jaw_axis_rotation_rad(Q) <= 0.05
        assert found.method == "reconfiguring_carry"
    finally:
        motion.set_layout(SceneSetup("milk1", "milk", None, [], (0.70, 0.10)))


def test_place_roll_turns_the_tcp_about_its_approach_axis():
    motion_cfg = MotionConfig()
    tcp_T_obj = tf.invert(tf.make_transform((0, 0, 0.10)) @ np.diag([-1.0, 1.0, -1.0, 1.0]))
    a = place_at_yaw((0.7, 0.1), 0.4, tcp_T_obj, motion_cfg)
    b = place_at_yaw((0.7, 0.1), 0.4, tcp_T_obj, motion_cfg, roll_rad=0.02)
    assert np.allclose(a.place[:3, 1], b.place[:3, 1])                   # same approach axis
    assert math.acos(-b.place[2, 2]) == pytest.approx(0.02, abs=1e-9)    # tilted by the roll

"""Grasp physics acceptance: the WSG50 closes on the 1.011 kg milk, lifts it 0.3 m and swings it at 1 m/s TCP speed;
the carton moves <= 2 mm relative to the gripper. Held by contacts and friction only (no constraints). The same for
the best grasp generated from the shape (ur5_planner.grasp_synthesis) of each model that no grasp table names."""
import math

import numpy as np
import pybullet
import pytest

import ur5_dynamics
import wsg50
from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER, load_workcell
from ros_utils import transforms as tf

ARM, GRIPPER = ARM_CONTROLLER, GRIPPER_CONTROLLER
DT_S = 0.01                                        # trajectory sample spacing
WORLD_R_TCP = np.diag([-1.0, 1.0, -1.0])           # approach (tcp y) along world +y, jaws along world x


def smooth(a, b, duration_s):
    s = DT_S * np.arange(1, int(round(duration_s / DT_S)) + 1) / duration_s
    s = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    return np.asarray(a) + np.outer(s, np.asarray(b) - np.asarray(a))


def cartesian_joints(base_T_world, xyz_path, q0):
    Q, q = [], q0
    for xyz in xyz_path:
        q = ur5_dynamics.inv_kin_tcp(base_T_world @ tf.make_transform(xyz, R=WORLD_R_TCP), q)
        assert q.shape == (6,), f"unreachable TCP position {xyz}"
        Q.append(q)
    return np.array(Q)


class Recorder:
    def __init__(self, sim, name="milk1"):
        self.sim = sim
        self.name = name
        self.tcp_T_obj = []
        self.tcp_speed = []

    def __call__(self):
        world_T_tcp, twist = self.sim.get_link_state("ur5", "tcp")
        self.tcp_T_obj.append(tf.invert(world_T_tcp) @ self.sim.get_model_state(self.name)[0])
        self.tcp_speed.append(np.linalg.norm(twist[:3]))


def execute(sim, Q, record=None):
    arm = sim.controller(ARM)
    V = np.gradient(Q, DT_S, axis=0)
    V[-1] = 0.0
    t = DT_S * np.arange(1, len(Q) + 1)
    goal = arm.make_goal(arm.validate_trajectory(arm.joint_names, t, Q, V))
    arm.command_trajectory(goal)
    while not goal.done.is_set():
        sim.step(5)
        if record:
            record()
        assert sim.time_s < 60.0
    assert goal.error_code == 0, goal.error_string
    return Q[-1]


def test_milk_carry_slips_at_most_2mm():
    carry_slips_at_most_2mm("milk1", "milk", tf.make_transform((0.40, 1.05, 0.75)),
                            np.array([0.40, 1.05, 0.85]), 0.071)     # TCP 0.10 above the carton base (spec 4.1)


@pytest.mark.parametrize("model", ["package", "can"])
def test_generated_grasp_carry_slips_at_most_2mm(model):
    from ur5_planner import grasp_synthesis
    # held at the gripper controller's grasp effort, the one the test closes with
    effort_n = abs(wsg50.load_config()["wsg50_joint_effort_controller"]["grasp_effort_n"])
    found = grasp_synthesis.synthesize_grasps(model, grasp_synthesis.SynthesisConfig(grip_force_n=effort_n))
    assert found.grasps, found.reason
    best = found.grasps[0]
    # the object turned so that the grasp's approach is along world +y, as the milk's
    world_T_obj = tf.make_transform((0.40, 1.05, 0.75)) @ tf.rot_z(math.pi / 2 - best.approach_yaw_rad)
    grasp_xyz = (world_T_obj @ np.append(best.center_m, 1.0))[:3]
    # pybullet loads a URDF cylinder as a convex hull with a 1 mm collision margin on each side (the can's 66 mm
    # reads 68.0 mm between the jaws); a box keeps its size
    margin_m = 0.002 if model == "can" else 0.0
    carry_slips_at_most_2mm(f"{model}1", model, world_T_obj, grasp_xyz, best.width_m + margin_m)


def carry_slips_at_most_2mm(name, model, world_T_obj, grasp_xyz, gap_m_expected):
    sim = load_workcell(physics={"obstacles": False})
    try:
        sim.spawn_model(name, model, world_T_obj)
        base_T_world = tf.invert(sim.get_model_state("ur5")[0])
        pre_xyz = grasp_xyz - [0.0, 0.15, 0.0]
        q = sim.hardware.position[:6].copy()
        q_pre = cartesian_joints(base_T_world, [pre_xyz], ur5_dynamics.HOME_Q)[0]
        q = execute(sim, smooth(q, q_pre, 2.0))
        q = execute(sim, cartesian_joints(base_T_world, smooth(pre_xyz, grasp_xyz, 1.5), q))
        sim.controller(GRIPPER).grasp()
        sim.step(800)                                              # 0.4 s effort ramp, then settle
        gap_m = 0.002 + sim.hardware.position[6] + sim.hardware.position[7]
        assert gap_m == pytest.approx(gap_m_expected, abs=1e-3)    # the jaws rest on the object (71 mm carton)
        rec = Recorder(sim, name)
        rec()
        lift_xyz = grasp_xyz + [0.0, 0.0, 0.30]
        q = execute(sim, cartesian_joints(base_T_world, smooth(grasp_xyz, lift_xyz, 0.8), q), rec)
        # swing about joint 1: trapezoidal speed profile, 1 m/s peak and 5 m/s^2 along the TCP's circle
        radius_m = np.linalg.norm(sim.get_link_state("ur5", "tcp")[0][:2, 3] - sim.get_model_state("ur5")[0][:2, 3])
        w_max, alpha, angle, th, w, Q = 1.0 / radius_m, 5.0 / radius_m, 0.8, 0.0, 0.0, []
        while th < angle - 1e-9:
            w = max(w - alpha * DT_S, 0.02) if w * w / (2 * alpha) >= angle - th else min(w + alpha * DT_S, w_max)
            th = min(angle, th + w * DT_S)
            Q.append(q - [th, 0, 0, 0, 0, 0])
        execute(sim, np.array(Q), rec)
        for _ in range(100):
            sim.step(5)
            rec()
        T0 = rec.tcp_T_obj[0]
        slip_mm = [1e3 * np.linalg.norm(T[:3, 3] - T0[:3, 3]) for T in rec.tcp_T_obj]
        tilt_deg = [np.degrees(tf.rotation_angle(T0[:3, :3].T @ T[:3, :3])) for T in rec.tcp_T_obj]
        assert max(rec.tcp_speed) >= 0.98                          # it did move at 1 m/s
        assert sim.get_model_state(name)[0][2, 3] == pytest.approx(world_T_obj[2, 3] + 0.30, abs=0.01)   # lifted 0.3 m
        assert max(slip_mm) <= 2.0, f"slip {max(slip_mm):.2f} mm"
        assert max(tilt_deg) <= 1.0, f"tilt {max(tilt_deg):.2f} deg"
        c = sim.client_id
        assert pybullet.getNumConstraints(physicsClientId=c) == 0  # held by friction, not by a constraint
    finally:
        sim.close()

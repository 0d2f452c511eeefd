"""Grasp physics acceptance: the WSG50 closes on the 1.011 kg milk, lifts it 0.3 m and swings it at 1 m/s TCP speed;
the carton moves <= 2 mm relative to the gripper. Held by contacts and friction only (no constraints)."""
import numpy as np
import pybullet
import pytest

import ur5_dynamics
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
    def __init__(self, sim):
        self.sim = sim
        self.tcp_T_obj = []
        self.tcp_speed = []

    def __call__(self):
        world_T_tcp, twist = self.sim.get_link_state("ur5", "tcp")
        self.tcp_T_obj.append(tf.invert(world_T_tcp) @ self.sim.get_model_state("milk1")[0])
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
    sim = load_workcell(physics={"obstacles": False})
    try:
        sim.spawn_model("milk1", "milk", tf.make_transform((0.40, 1.05, 0.75)))
        base_T_world = tf.invert(sim.get_model_state("ur5")[0])
        grasp_xyz = np.array([0.40, 1.05, 0.85])                   # TCP 0.10 above the carton base (spec 4.1)
        pre_xyz = grasp_xyz - [0.0, 0.15, 0.0]
        q = sim.hardware.position[:6].copy()
        q_pre = cartesian_joints(base_T_world, [pre_xyz], ur5_dynamics.HOME_Q)[0]
        q = execute(sim, smooth(q, q_pre, 2.0))
        q = execute(sim, cartesian_joints(base_T_world, smooth(pre_xyz, grasp_xyz, 1.5), q))
        sim.controller(GRIPPER).grasp()
        sim.step(800)                                              # 0.4 s effort ramp, then settle
        gap_m = 0.002 + sim.hardware.position[6] + sim.hardware.position[7]
        assert gap_m == pytest.approx(0.071, abs=1e-3)             # the jaws rest on the 71 mm carton
        rec = Recorder(sim)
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
        assert sim.get_model_state("milk1")[0][2, 3] == pytest.approx(1.05, abs=0.01)   # lifted 0.3 m
        assert max(slip_mm) <= 2.0, f"slip {max(slip_mm):.2f} mm"
        assert max(tilt_deg) <= 1.0, f"tilt {max(tilt_deg):.2f} deg"
        c = sim.client_id
        assert pybullet.getNumConstraints(physicsClientId=c) == 0  # held by friction, not by a constraint
    finally:
        sim.close()

"""Acceptance tests of the Simulator with its in-loop controllers (no ROS): holding, steps, tracking, determinism,
model services. Each runs a few seconds of sim time as fast as possible."""
import numpy as np
import pytest

from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER, ModelError, load_workcell
from ros_utils import transforms as tf

HOME = np.array([1.57, -1.57, 1.57, 1.57, 1.57, 0.0])
ARM = ARM_CONTROLLER
KP, KD = 800.0, 200.0


@pytest.fixture
def sim():
    s = load_workcell(world=False)
    yield s
    s.close()


def arm_q(sim):
    return sim.hardware.position[:6].copy()


def test_holds_home_under_gravity(sim):
    sim.step(1000)
    assert np.max(np.abs(arm_q(sim) - HOME)) <= 1e-3
    assert not sim.controller(ARM).saturation_count.any()


def step_model(t_s, e0):
    """Error of ë + Kd ė + Kp e = 0 from e(0) = e0, ė(0) = 0 (two real poles)."""
    p1 = -KD / 2 + np.sqrt(KD ** 2 / 4 - KP)
    p2 = -KD / 2 - np.sqrt(KD ** 2 / 4 - KP)
    return e0 * (p2 * np.exp(p1 * t_s) - p1 * np.exp(p2 * t_s)) / (p2 - p1)


def test_model_poles_match_the_spec():
    p1 = -KD / 2 + np.sqrt(KD ** 2 / 4 - KP)
    assert p1 == pytest.approx(-4.10, abs=0.02)
    t = np.linspace(0, 3, 30001)
    settle = t[np.nonzero(np.abs(step_model(t, 1.0)) > 0.01)[0][-1]]
    assert settle == pytest.approx(1.1, abs=0.05)


@pytest.mark.parametrize("joint", range(6))
def test_setpoint_step_settles_as_the_gains_predict(joint):
    sim = load_workcell(world=False)
    try:
        sim.step(200)
        e0 = 0.02
        q_d = arm_q(sim)
        q_d[joint] += e0
        sim.controller(ARM).command_setpoint(q_d)
        n = 1500
        err = np.empty(n)
        for k in range(n):
            sim.step()
            err[k] = q_d[joint] - sim.hardware.position[joint]
        t = sim.dt_s * np.arange(1, n + 1)
        model = step_model(t, e0)
        assert np.max(np.abs(err - model)) <= 0.1 * e0          # the response matches the model within 10 %
        assert err.min() >= -0.01 * e0                           # no overshoot (beyond 1 % noise)
        settle_meas = t[np.nonzero(np.abs(err) > 0.01 * e0)[0][-1]]
        settle_model = t[np.nonzero(np.abs(model) > 0.01 * e0)[0][-1]]
        assert settle_meas == pytest.approx(settle_model, rel=0.10)
        assert not sim.controller(ARM).saturation_count.any()
    finally:
        sim.close()


def five_second_trajectory(q0):
    """A smooth 5 s joint trajectory (quintic blends through 5 waypoints) sampled at 10 ms, with velocities."""
    dt = 0.01
    t = dt * np.arange(1, 501)
    amp = np.array([0.5, 0.3, -0.4, 0.6, 0.5, 0.8])
    s = t / t[-1]
    phase = 2 * np.pi * s
    Q = q0 + amp * (0.5 - 0.5 * np.cos(phase))[:, None] * np.sin(phase / 2)[:, None]
    V = np.gradient(Q, dt, axis=0)
    V[-1] = 0.0
    return t, Q, V


def test_tracks_a_five_second_trajectory(sim):
    arm = sim.controller(ARM)
    t, Q, V = five_second_trajectory(HOME)
    goal = arm.make_goal(arm.validate_trajectory(arm.joint_names, t, Q, V))
    arm.command_trajectory(goal)
    while not goal.done.is_set() and sim.time_s < 7.0:
        sim.step(10)
    assert goal.error_code == 0, goal.error_string
    assert goal.max_error <= 5e-3
    assert np.max(np.abs(arm_q(sim) - Q[-1])) <= 0.01


def test_invalid_trajectories_are_rejected_with_their_codes(sim):
    from ur5_controllers import trajectory as tj
    arm = sim.controller(ARM)
    names = arm.joint_names
    with pytest.raises(tj.TrajectoryError) as e:
        arm.validate_trajectory(names[:5] + ["jointX"], [1.0], [HOME])
    assert e.value.code == tj.INVALID_JOINTS
    with pytest.raises(tj.TrajectoryError) as e:
        arm.validate_trajectory(names, [1.0, 1.0], [HOME, HOME])
    assert e.value.code == tj.INVALID_GOAL
    with pytest.raises(tj.TrajectoryError) as e:
        arm.validate_trajectory(names, [1.0], [HOME + [4.0, 0, 0, 0, 0, 0]])
    assert e.value.code == tj.INVALID_GOAL and "outside" in str(e.value)
    # joint order in the message may differ: the controller reorders
    traj = arm.validate_trajectory(names[::-1], [1.0], [HOME[::-1]])
    np.testing.assert_allclose(traj.positions[0], HOME)


def test_path_tolerance_violation_aborts(sim):
    from ur5_controllers import trajectory as tj
    arm = sim.controller(ARM)
    q1 = HOME + [1.5, 0, 0, 0, 0, 0]           # 1.5 rad in 0.2 s: far beyond what the arm can track
    goal = arm.make_goal(arm.validate_trajectory(arm.joint_names, [0.2], [q1]), path_tolerance=np.full(6, 0.05))
    arm.command_trajectory(goal)
    sim.step(1000)
    assert goal.done.is_set() and goal.error_code == tj.PATH_TOLERANCE_VIOLATED


def joint_run(seed, steps=800):
    sim = load_workcell(physics={"seed": seed, "objects": True})
    try:
        arm = sim.controller(ARM)
        t, Q, V = five_second_trajectory(HOME)
        arm.command_trajectory(arm.make_goal(arm.validate_trajectory(arm.joint_names, t, Q, V)))
        sim.controller(GRIPPER_CONTROLLER).grasp()
        out = np.empty((steps, len(sim.hardware.position)))
        for k in range(steps):
            sim.step()
            out[k] = sim.hardware.position
        return out
    finally:
        sim.close()


def test_same_seed_gives_the_same_joint_trajectory():
    a, b = joint_run(3), joint_run(3)
    assert np.max(np.abs(a - b)) <= 1e-12


def test_model_round_trip_and_bad_input():
    sim = load_workcell()
    try:
        T = tf.make_transform((0.3, 1.0, 0.76), rpy=(0.0, 0.0, 0.4))
        sim.spawn_model("milk1", "milk", T)
        got, twist = sim.get_model_state("milk1")
        np.testing.assert_allclose(got, T, atol=1e-6)
        np.testing.assert_allclose(twist, 0.0, atol=1e-9)
        T2 = tf.make_transform((0.5, 1.05, 0.80), rpy=(0.0, 0.0, -1.0))
        sim.set_model_state("milk1", T2)
        np.testing.assert_allclose(sim.get_model_state("milk1")[0], T2, atol=1e-6)
        sim.step(500)                                   # falls 5 cm onto the pick pad and stays upright
        world_T_milk = sim.get_model_state("milk1")[0]
        assert world_T_milk[2, 3] == pytest.approx(0.75, abs=2e-3)
        assert world_T_milk[2, 2] > 0.999
        tcp, _ = sim.get_link_state("ur5", "tcp")
        np.testing.assert_allclose(tcp[:3, 3], (0.2909, 0.8482, 1.0211), atol=2e-3)
        np.testing.assert_allclose(sim.get_model_state("ur5")[0][:3, 3], (0.40, 0.55, 0.74), atol=1e-9)
        for bad in (lambda: sim.spawn_model("milk1", "milk", T),          # taken
                    lambda: sim.spawn_model("x", "no_such_model", T),
                    lambda: sim.spawn_model("../evil", "milk", T),
                    lambda: sim.spawn_model("m" * 65, "milk", T),                 # names: 1 to 64 of [A-Za-z0-9_]
                    lambda: sim.spawn_model("", "milk", T),
                    lambda: sim.spawn_model("milk-2", "milk", T),
                    lambda: sim.spawn_model("m2", "../milk", T),
                    lambda: sim.spawn_model("m2", "milk", np.full((4, 4), np.nan)),
                    lambda: sim.set_model_state("milk1", np.diag([1.0, 1.0, -1.0, 1.0])),   # a reflection
                    lambda: sim.set_model_state("nobody", T),
                    lambda: sim.get_model_state("nobody"),
                    lambda: sim.get_link_state("ur5", "no_link"),
                    lambda: sim.delete_model("ur5"),
                    lambda: sim.set_model_state("ur5", T)):
            with pytest.raises(ValueError):
                bad()
        sim.delete_model("milk1")
        assert "milk1" not in sim.model_names()
        with pytest.raises(ModelError):
            sim.delete_model("milk1")
    finally:
        sim.close()


def test_reset_world_restores_models_and_the_robot():
    sim = load_workcell(physics={"objects": True})
    try:
        T0 = sim.get_model_state("milk")[0]
        sim.set_model_state("milk", tf.make_transform((0.6, 1.0, 0.9)))
        arm = sim.controller(ARM)
        arm.command_setpoint(HOME + 0.2)
        sim.step(500)
        sim.reset_world()
        np.testing.assert_allclose(sim.get_model_state("milk")[0], T0, atol=1e-6)
        np.testing.assert_allclose(arm_q(sim), HOME, atol=1e-9)
        sim.step(300)
        assert np.max(np.abs(arm_q(sim) - HOME)) <= 1e-3    # the controller restarted at the home pose
    finally:
        sim.close()


def test_controller_names_are_those_of_controllers_yaml():
    import yaml
    from bullet_sim import config_dir
    from bullet_sim.config import GRIPPER_OPEN_Q, SimConfig
    names = yaml.safe_load((config_dir() / "controllers.yaml").read_text())
    assert {ARM_CONTROLLER, GRIPPER_CONTROLLER} <= set(names)
    assert SimConfig().home_q_rad == HOME.tolist() and set(GRIPPER_OPEN_Q.values()) == {0.05}

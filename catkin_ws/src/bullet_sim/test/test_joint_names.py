"""Joint names configurable end to end in the simulator: the UR5 with ur_robot_driver's joint names (the URDF's
xacro arg) and config/controllers_real_names.yaml starts at home and its controllers drive it."""
import numpy as np
import pytest

import ur5_description
from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER, load_workcell
from bullet_sim.config import load_controller_configs, merge_config

UR = ur5_description.UR_ARM_JOINT_NAMES


def test_merge_config_merges_mappings_and_replaces_the_rest():
    base = {"a": {"x": 1, "y": [1, 2], "z": {"p": 1}}, "b": 2}
    assert merge_config(base, {"a": {"y": [3], "z": {"q": 2}}}) == {"a": {"x": 1, "y": [3], "z": {"p": 1, "q": 2}},
                                                                   "b": 2}
    assert base["a"]["y"] == [1, 2]                         # the base is not modified


def test_the_real_names_override():
    configs = load_controller_configs("controllers_real_names.yaml")
    arm = configs[ARM_CONTROLLER]
    assert tuple(arm["joint_names"]) == UR and arm["ros_namespace"] == "scaled_pos_joint_traj_controller"
    assert configs[GRIPPER_CONTROLLER]["wsg_50_namespace"] == "/wsg_50_driver"
    assert arm["kp"] == load_controller_configs()[ARM_CONTROLLER]["kp"]     # everything else as controllers.yaml
    from ros_utils.params import ConfigError
    with pytest.raises(ConfigError, match="no_such.yaml"):
        load_controller_configs("no_such.yaml")


def test_a_ur_named_robot_starts_at_home_and_follows_a_trajectory():
    sim = load_workcell(physics={"obstacles": False},
                        controllers=load_controller_configs("controllers_real_names.yaml"),
                        robot_description=ur5_description.urdf_xml(arm_joint_names=UR))
    try:
        hw = sim.hardware
        assert set(UR) <= set(hw.joint_names) and "joint1" not in hw.joint_names
        home = np.array([hw.position[hw.joint_names.index(n)] for n in UR])
        np.testing.assert_allclose(home, ur5_description.HOME_Q_RAD, atol=1e-9)     # home by chain order
        arm = sim.controller(ARM_CONTROLLER)
        assert arm.joint_names == list(UR)
        target = home + 0.1
        names = list(UR)[::-1]                                 # in another order: mapped by name
        goal = arm.make_goal(arm.validate_trajectory(names, [1.0], [target[::-1]]))
        arm.command_trajectory(goal)
        while not goal.done.is_set():
            sim.step(10)
            assert sim.time_s < 10.0
        assert goal.error_code == 0, goal.error_string
        np.testing.assert_allclose([hw.position[hw.joint_names.index(n)] for n in UR], target, atol=0.01)
    finally:
        sim.close()


def test_home_q_rad_must_match_the_chain():
    from bullet_sim import BulletSimError
    with pytest.raises(BulletSimError, match="no link 'flange_x'"):
        load_workcell(physics={"obstacles": False, "robot_tip_link": "flange_x"})

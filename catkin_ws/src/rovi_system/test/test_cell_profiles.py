"""The cell profiles (config/sim_cell.yaml, config/real_cell.yaml) name what the simulator serves: the sim profile
its defaults, the real-cell profile what it serves with bullet_sim's controllers_real_names.yaml."""
from pathlib import Path

import ur5_description
from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER
from bullet_sim.config import load_controller_configs
from ros_utils.params import load_yaml_file
from rovi_system.pipeline.ros_workcell import load_profile

CONFIG = Path(__file__).resolve().parents[1] / "config"


def served(controllers):
    """The names the simulator serves for a controllers configuration (as the controllers' ROS interfaces make
    them: <ros_namespace or controller name>/...)."""
    arm, gripper = controllers[ARM_CONTROLLER], controllers[GRIPPER_CONTROLLER]
    arm_ns = "/" + (arm.get("ros_namespace") or ARM_CONTROLLER)
    gripper_ns = "/" + (gripper.get("ros_namespace") or GRIPPER_CONTROLLER)
    return {"arm_action": arm_ns + "/follow_joint_trajectory", "arm_state_topic": arm_ns + "/state",
            "arm_joint_names": list(arm["joint_names"]), "gripper_action": gripper_ns + "/gripper_cmd",
            "gripper_services_ns": gripper.get("wsg_50_namespace", "/wsg_50_driver")}


def test_profiles_load_as_workcell_configs():
    for name in ("sim_cell.yaml", "real_cell.yaml"):
        load_profile(CONFIG / name)                    # unknown keys or wrong types would raise


def test_sim_profile_names_what_the_simulator_serves():
    profile = load_yaml_file(CONFIG / "sim_cell.yaml")
    for key, value in served(load_controller_configs()).items():
        assert profile[key] == value, key
    assert profile["arm_joint_names"] == list(ur5_description.ARM_JOINT_NAMES)


def test_real_cell_profile_has_the_drivers_names_and_the_override_serves_them():
    profile = load_yaml_file(CONFIG / "real_cell.yaml")
    assert profile["arm_action"] == "/scaled_pos_joint_traj_controller/follow_joint_trajectory"   # ur_robot_driver
    assert profile["arm_joint_names"] == list(ur5_description.UR_ARM_JOINT_NAMES)
    assert profile["gripper_services_ns"] == "/wsg_50_driver"                                  # the WSG50 driver
    assert profile["cloud_topic"] == "/camera/depth_registered/points"                          # openni / freenect
    for key, value in served(load_controller_configs("controllers_real_names.yaml")).items():
        assert profile[key] == value, key

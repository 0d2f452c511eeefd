"""WSG50 gripper: configuration constants (from config/wsg50.yaml) and, in submodules, the gripper controller.

``load_config()`` returns the parsed ``config/wsg50.yaml``; ``EE_T_TCP`` is the 4x4 flange-to-TCP transform.
``wsg50.joint_effort_controller.JointEffortController`` runs on rovi_control's controller interface; its ROS
interface (``wsg50.ros_interface``) is imported only by a ROS node.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from ros_utils.packages import package_root
from ros_utils.params import load_yaml_file

__all__ = ["PACKAGE_PATH", "CONFIG_PATH", "load_config", "EE_T_TCP", "FINGER_JOINT_NAMES", "STROKE_M",
           "MIN_GAP_M", "MAX_GAP_M", "PAD_HEIGHT_M", "PAD_LENGTH_M", "PAD_TIP_REACH_M", "HOUSING_HALF_HEIGHT_M",
           "HOUSING_DEPTH_M", "MAX_GRIP_FORCE_N", "jaw_gap_m"]


PACKAGE_PATH: Path = package_root("wsg50", globals().get("__path__", []), "config")
CONFIG_PATH: Path = PACKAGE_PATH / "config" / "wsg50.yaml"


def load_config(path: Path = CONFIG_PATH) -> dict:
    """Parse the gripper YAML (default config/wsg50.yaml) into a dict."""
    return load_yaml_file(path, what="gripper config")


_CONFIG = load_config()
EE_T_TCP: np.ndarray = np.eye(4)
EE_T_TCP[:3, 3] = _CONFIG["ee_T_tcp"]
EE_T_TCP.setflags(write=False)
FINGER_JOINT_NAMES = tuple(_CONFIG["finger_joint_names"])
STROKE_M = float(_CONFIG["stroke_m"])
MIN_GAP_M = float(_CONFIG["min_gap_m"])
MAX_GAP_M = MIN_GAP_M + 2.0 * STROKE_M            # both jaws fully open
PAD_HEIGHT_M = float(_CONFIG["pad_height_m"])
PAD_LENGTH_M = float(_CONFIG["pad_length_m"])
PAD_TIP_REACH_M = float(_CONFIG["pad_tip_reach_m"])
HOUSING_HALF_HEIGHT_M = float(_CONFIG["housing_half_height_m"])
HOUSING_DEPTH_M = float(_CONFIG["housing_depth_m"])
MAX_GRIP_FORCE_N = float(_CONFIG["max_grip_force_n"])
del _CONFIG


def jaw_gap_m(q_r_m: float, q_l_m: float) -> float:
    """Distance between the two tip pads for finger joint positions q_r, q_l (m)."""
    return MIN_GAP_M + float(q_r_m) + float(q_l_m)

"""Grasp transforms and the report's eq. (12): base_T_tcp = base_T_world * world_T_obj * obj_T_grasp.

T_SIDE / T_TOP are the reachability grasps of workcell-spec 4.1 as obj_T_tcp (TCP in the object frame);
``obj_T_ee`` turns one into the flange pose the report's eq. (10) uses (obj_T_tcp * tcp_T_ee).
"""
from __future__ import annotations

import numpy as np
from ros_utils.transforms import invert, rot_x, translation

from .scene import _pose

EE_T_TCP = translation(0.0, 0.1507, 0.0)
# Side grasp: TCP 0.10 above the object's base, approach (TCP +y) horizontal along world +y.
T_SIDE = translation(0.0, 0.0, 0.10)
# Top grasp: TCP 0.20 above the base, turned -pi/2 about x so the approach points down.
T_TOP = translation(0.0, 0.0, 0.20) @ rot_x(-np.pi / 2)
PICK_OFFSET = T_SIDE
GRASPS = {"side": T_SIDE, "top": T_TOP}


def get_tcp_given_pose(world_T_obj, obj_T_grasp, world_T_base) -> np.ndarray:
    """base_T_tcp of a grasp (report eq. 12): inv(world_T_base) @ world_T_obj @ obj_T_grasp."""
    return (invert(_pose(world_T_base, "world_T_base")) @ _pose(world_T_obj, "world_T_obj")
            @ _pose(obj_T_grasp, "obj_T_grasp"))


def obj_T_ee(obj_T_tcp, ee_T_tcp=EE_T_TCP) -> np.ndarray:
    """The flange pose of a grasp given as a TCP pose: obj_T_tcp @ inv(ee_T_tcp)."""
    return _pose(obj_T_tcp, "obj_T_tcp") @ invert(ee_T_tcp)

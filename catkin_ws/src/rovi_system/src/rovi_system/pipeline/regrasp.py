"""The regrasp fallback: pick the object, set it down on the pick pad at a better pose, release it, pick it again.

Where no grasp of the object as it stands has an upright carry to the place (behind the crate, the arm's forearm
or the crate blocks every face's carry), a short pick and put-down on the pick pad itself often has one: it moves
the object out from behind the crate and turns it, so that another face points at the robot. The object is moved
by the gripper only. A set-down is accepted only where the second pick, planned from the retreat with the object
standing at the set-down pose, has an upright carry (the strategies without a regrasp: no loops).
"""
from __future__ import annotations

import dataclasses
import math
from typing import List, Optional

import numpy as np

from ros_utils import transforms as tf

from .grasp import GraspPlan, PlacePlan, place_at_yaw
from .scene import PAD_TOP_Z_M, SceneSetup
from .status import Fallback, Feasibility, Verdict


def set_down_candidates(grasp: GraspPlan, world_T_obj: np.ndarray, targets_xy, motion, min_move_m: float,
                        height_m: float, yaw_offsets_rad=(0.0, math.pi / 2, -math.pi / 2, math.pi)
                        ) -> List[PlacePlan]:
    """Set-down poses on the pick pad for the object held as ``grasp`` holds it: each target xy farther than
    ``min_move_m`` from where it stands, approached along the grasp's approach yaw plus each of
    ``yaw_offsets_rad`` in turn (the object turns with the approach); the pre-place ``height_m`` above the
    set-down."""
    pad = dataclasses.replace(motion, place_surface_z_m=PAD_TOP_Z_M, pre_place_height_m=height_m)
    tcp_T_obj = tf.invert(grasp.obj_T_tcp)
    out = []
    for xy in targets_xy:
        if math.hypot(xy[0] - world_T_obj[0, 3], xy[1] - world_T_obj[1, 3]) < min_move_m:
            continue
        for offset in yaw_offsets_rad:
            out.append(place_at_yaw(xy, float(tf.wrap_angle(grasp.approach_yaw_rad + offset)), tcp_T_obj, pad))
    return out


def standing_pose(set_down: PlacePlan) -> np.ndarray:
    """Where the object will stand after the set-down: on the pad, upright, at the set-down's yaw."""
    T = set_down.world_T_obj_place
    return tf.make_transform((T[0, 3], T[1, 3], PAD_TOP_Z_M)) @ tf.rot_z(tf.yaw_of(T))


def plan_regrasp(planner, scene: SceneSetup, pick, budget: dict, first_face: int) -> object:
    """A ``TaskPlan`` whose first leg sets the object down (``places``: the set-down candidates) and whose
    ``regrasp`` is the second pick's plan from the retreat, or the Verdict why there is none. ``pick``: a
    reachable grasp whose lift is feasible (``task_plan._Pick``); ``budget["second_plans"]``: how many second
    picks may still be planned in this task plan (each is a full task plan), decremented here; ``first_face``: the
    first reachable face (another is a fallback too). The planning scene is left as it was."""
    from .task_plan import TaskPlan, _Attached

    cfg, motion = planner.config, planner.motion
    t = cfg.task_plan
    name = scene.object_name
    world_T_obj = motion.scene.object_pose(name)
    candidates = set_down_candidates(pick.grasp, world_T_obj, t.regrasp_targets_xy_m, cfg.motion,
                                     t.regrasp_min_move_m, t.regrasp_lift_m, t.regrasp_yaw_offsets_rad)
    reasons = []
    for index, set_down in enumerate(candidates):
        if budget["second_plans"] <= 0:
            reasons.append(f"{len(candidates) - index} set-downs not tried (regrasp_max_second_plans)")
            break
        with _Attached(motion, name, pick.q_grasp):
            carry = motion.upright_carry(pick.q_lift, set_down.pre_place, allow_roll_over=False,
                                         accept_end=lambda q, s=set_down: motion._lines_from(q, [s.place, s.retreat]))
            if not carry.success:
                reasons.append(f"set-down {index}: {carry.message}")
                continue
            q_retreat = _retreat_state(motion, carry.trajectory.q_rad[-1], set_down)
        budget["second_plans"] -= 1
        motion.scene.move_object(name, standing_pose(set_down))
        try:
            second = planner.plan(scene, standing_pose(set_down), q_retreat, strategies=("upright",))
        finally:
            motion.scene.move_object(name, world_T_obj)
        if not second.feasible:
            reasons.append(f"set-down {index}, then {second.code.name}")
            continue
        fallbacks = [Fallback.REGRASP] + ([Fallback.OTHER_GRASP_FACE] if pick.index != first_face else [])
        return TaskPlan(True, Feasibility.FEASIBLE, "", fallbacks=tuple(fallbacks), grasp_index=pick.index,
                        grasp=pick.grasp, q_pre_pick=pick.q_pre_pick, q_grasp=pick.q_grasp, q_lift=pick.q_lift,
                        places=candidates, place_index=index, place=set_down, carry_kind="upright", carry=carry,
                        q_pre_place=carry.trajectory.q_rad[-1], regrasp=second)
    return Verdict(Feasibility.NO_UPRIGHT_CARRY, "regrasp: " + ("; ".join(reasons[:4]) or "no set-down pose"))


def _retreat_state(motion, q_pre_place, set_down: PlacePlan) -> Optional[np.ndarray]:
    """The joint state at the end of the set-down's descent and retreat lines (checked feasible already)."""
    q = np.asarray(q_pre_place, dtype=float)
    for goal in (set_down.place, set_down.retreat):
        q = motion.line(q, goal).trajectory.q_rad[-1]
    return q

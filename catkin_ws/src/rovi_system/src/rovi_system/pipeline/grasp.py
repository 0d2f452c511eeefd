"""Grasp geometry: the side grasp from the lookup table, its pre-pick pose, the slide-in approach and the place.

Frames (world unless named): ``world_T_obj`` is the object's frame (bottom centre, z up); the TCP frame has its
approach axis along +y and its z axis pointing down for a side grasp (``WORLD_R_TCP_SIDE`` for an approach along
world +y), so rotating the approach about the vertical rotates the TCP about its own z.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ros_utils import transforms as tf

from .config import GraspSpec, MotionConfig

#: TCP orientation of a side grasp approaching along world +y, jaws along world x (TCP z down).
WORLD_R_TCP_SIDE = np.diag([-1.0, 1.0, -1.0])


@dataclasses.dataclass
class GraspPlan:
    """The TCP poses of one pick and place, all world_T_tcp (4, 4)."""
    world_T_obj: np.ndarray          # the estimate the grasp was computed from
    approach_yaw_rad: float          # direction of the approach (TCP +y) in the world xy plane
    pre_pick: np.ndarray
    grasp: np.ndarray
    lift: np.ndarray
    obj_T_tcp: np.ndarray            # the grasp in the object frame (T_grasp)
    width_m: float = math.nan        # the jaw gap expected on the object (verified after the close)


@dataclasses.dataclass
class PlacePlan:
    """Where the held object goes: TCP poses above the target, at the release height and after the retreat."""
    approach_yaw_rad: float
    pre_place: np.ndarray
    place: np.ndarray
    retreat: np.ndarray
    world_T_obj_place: np.ndarray    # the object frame at the release (what the TCP pose implies)


def side_tcp_rotation(approach_yaw_rad: float) -> np.ndarray:
    """World rotation of the TCP whose approach axis (+y) points along ``approach_yaw_rad`` in the xy plane."""
    return tf.rot_z(approach_yaw_rad - math.pi / 2)[:3, :3] @ WORLD_R_TCP_SIDE


def candidate_approach_yaws(object_yaw_rad: float, preferred_yaw_rad: float, symmetry_order: int,
                            step_rad: float = math.radians(15.0)) -> list:
    """The approach yaws a grasp may use, nearest ``preferred_yaw_rad`` first.

    Order n > 0: the object's yaw plus multiples of 2 pi / n (the four face normals of a square box for n = 4).
    Order 0 (rotationally symmetric): the preferred yaw plus multiples of ``step_rad``.
    """
    if symmetry_order == 0:
        count = int(round(2.0 * math.pi / step_rad))
        yaws = [preferred_yaw_rad + k * step_rad for k in range(count)]
    else:
        period = 2.0 * math.pi / symmetry_order
        yaws = [object_yaw_rad + k * period for k in range(symmetry_order)]
    yaws = [float(tf.wrap_angle(y)) for y in yaws]
    return sorted(yaws, key=lambda y: abs(float(tf.wrap_angle(y - preferred_yaw_rad))))


def yaw_from_base(world_T_base: np.ndarray, xy) -> float:
    """Direction [rad] from the robot base axis to a world xy point (a natural reach direction)."""
    d = np.asarray(xy[:2], dtype=float) - world_T_base[:2, 3]
    return float(math.atan2(d[1], d[0]))


def grasp_at_yaw(world_T_obj: np.ndarray, approach_yaw_rad: float, spec: GraspSpec,
                 motion: MotionConfig) -> GraspPlan:
    """Grasp, pre-pick (backed off along the approach) and lift poses for one approach yaw.

    Only the object's position and yaw are used: it stands upright on the table (the estimator's prior), so a
    small estimated tilt never tilts the gripper.
    """
    world_T_obj = tf.check_rigid(world_T_obj, "world_T_obj")
    upright = tf.make_transform(world_T_obj[:3, 3]) @ tf.rot_z(tf.yaw_of(world_T_obj))
    R = side_tcp_rotation(approach_yaw_rad)
    grasp = tf.make_transform(upright[:3, 3] + np.asarray(spec.tcp_offset_m), R=R)
    pre_pick = grasp.copy()
    pre_pick[:3, 3] -= spec.pre_pick_distance_m * R[:, 1]
    lift = grasp.copy()
    lift[2, 3] += motion.lift_m
    return GraspPlan(world_T_obj, float(approach_yaw_rad), pre_pick, grasp, lift, tf.invert(upright) @ grasp,
                     spec.width_m)


def generated_grasp(world_T_obj: np.ndarray, candidate, spec: GraspSpec, motion: MotionConfig) -> GraspPlan:
    """The grasp of one generated candidate (``ur5_planner.grasp_synthesis.AntipodalGrasp``, object frame): the TCP
    at its centre, approaching along its yaw, both turned with the object's yaw; its own jaw gap."""
    world_T_obj = tf.check_rigid(world_T_obj, "world_T_obj")
    yaw = tf.yaw_of(world_T_obj)
    upright = tf.make_transform(world_T_obj[:3, 3]) @ tf.rot_z(yaw)
    centre = upright @ np.append(np.asarray(candidate.center_m, dtype=float), 1.0)
    at_centre = dataclasses.replace(spec, tcp_offset_m=tuple(centre[:3] - upright[:3, 3]))
    plan = grasp_at_yaw(world_T_obj, float(tf.wrap_angle(yaw + candidate.approach_yaw_rad)), at_centre, motion)
    return dataclasses.replace(plan, width_m=float(candidate.width_m))


def box_yaw_from_jaw_gap(gap_m: float, width_m: float) -> float:
    """|yaw| [rad] of a box of square section (side ``width_m``) between parallel jaws that closed to ``gap_m``.

    Turned by theta in [0, pi/4] from square to the jaws, the section spans width_m (cos theta + sin theta) across
    them, and the jaws touch it on two opposite vertical edges only; a gap at or under ``width_m`` gives 0.
    """
    if gap_m <= width_m:
        return 0.0
    return math.asin(min(gap_m / (math.sqrt(2.0) * width_m), 1.0)) - math.pi / 4


def turned_about_vertical(world_T_tcp: np.ndarray, pivot_xyz, yaw_rad: float) -> np.ndarray:
    """``world_T_tcp`` turned by ``yaw_rad`` about the world vertical through ``pivot_xyz``."""
    pivot = np.asarray(pivot_xyz, dtype=float)
    return tf.make_transform(pivot) @ tf.rot_z(yaw_rad) @ tf.make_transform(-pivot) @ world_T_tcp


def grasp_candidates(world_T_obj: np.ndarray, spec: GraspSpec, motion: MotionConfig,
                     world_T_base: np.ndarray) -> list:
    """Every grasp of the lookup table's kind for this object pose, the approach nearest the base-to-object
    direction first (the pipeline takes the first one the arm can reach without collisions). For grasps generated
    from the shape (``spec.candidates``): the candidates' quality tiers (``spec.quality_tier`` wide) best first,
    within a tier the approach nearest the base-to-object direction first."""
    world_T_obj = tf.check_rigid(world_T_obj, "world_T_obj")
    preferred = yaw_from_base(world_T_base, world_T_obj[:3, 3])
    candidates = getattr(spec, "candidates", ())
    if candidates:
        best = candidates[0].quality
        plans = [(int((best - c.quality) // spec.quality_tier), generated_grasp(world_T_obj, c, spec, motion))
                 for c in candidates]
        plans.sort(key=lambda tp: (tp[0], abs(float(tf.wrap_angle(tp[1].approach_yaw_rad - preferred)))))
        return [plan for _, plan in plans]
    yaws = candidate_approach_yaws(tf.yaw_of(world_T_obj), preferred, spec.symmetry_order)
    return [grasp_at_yaw(world_T_obj, yaw, spec, motion) for yaw in yaws]


def place_at_yaw(place_xy, approach_yaw_rad: float, tcp_T_obj: np.ndarray, motion: MotionConfig,
                 roll_rad: float = 0.0) -> PlacePlan:
    """TCP poses that put the held object (``tcp_T_obj``, as grasped) upright at ``place_xy``, approached along
    ``approach_yaw_rad``: released ``place_height_m`` above the place surface, then the TCP backs off along its
    approach axis. ``roll_rad`` turns the TCP (and the object) about the approach axis: a small roll moves an arm
    whose wrist would sit exactly on a joint limit (q6 = pi) off it."""
    R = side_tcp_rotation(approach_yaw_rad) @ tf.rot_y(roll_rad)[:3, :3]
    obj_in_tcp = tf.check_rigid(tcp_T_obj, "tcp_T_obj")
    world_T_obj = tf.make_transform((place_xy[0], place_xy[1], motion.place_surface_z_m + motion.place_height_m),
                                    R=R @ obj_in_tcp[:3, :3])
    place = world_T_obj @ tf.invert(obj_in_tcp)
    pre_place = place.copy()
    pre_place[2, 3] += motion.pre_place_height_m
    retreat = place.copy()
    retreat[:3, 3] -= motion.retreat_distance_m * place[:3, 1]
    return PlacePlan(float(approach_yaw_rad), pre_place, place, retreat, world_T_obj)


def place_candidates(place_xy, tcp_T_obj: np.ndarray, motion: MotionConfig, world_T_base: np.ndarray,
                     step_rad: float = math.radians(15.0), rolls_rad=(0.0,)) -> list:
    """Place poses over the approach yaws (the object's yaw at the place is free), nearest the base-to-target
    direction first, each with the rolls ``rolls_rad`` in turn."""
    preferred = yaw_from_base(world_T_base, place_xy)
    return [place_at_yaw(place_xy, yaw, tcp_T_obj, motion, roll)
            for yaw in candidate_approach_yaws(0.0, preferred, 0, step_rad) for roll in rolls_rad]

"""Reachability analysis (report 3.1, eq. 10): for a base position, rotate the grasp about the object's z in
``yaw_samples`` steps over [0, 2 pi] (both ends included, as the original's i = 0..180 at 2 deg) and count the
collision-free IK solutions (up to 8 per pose)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from ros_utils.transforms import make_transform, rot_z

from .grasp import get_tcp_given_pose


@dataclass
class ReachabilityCell:
    base_xy: tuple
    poses: int           # yaw samples tried
    solutions: int       # IK solutions within the joint limits
    collision_free: int  # ... of which collision-free (the reachability score)


def count_reachable(planner, world_T_obj, obj_T_grasp, yaw_samples: int = 181) -> ReachabilityCell:
    """Score of the scene's current base pose: collision-free IK solutions over the grasp rotations."""
    scene = planner.scene
    world_T_base = scene.world_T_base
    solutions = []
    for theta in np.linspace(0.0, 2.0 * np.pi, yaw_samples):
        base_T_tcp = get_tcp_given_pose(world_T_obj @ rot_z(theta), obj_T_grasp, world_T_base)
        solutions.append(planner.ik(base_T_tcp))
    Q = np.concatenate(solutions) if solutions else np.zeros((0, 6))
    valid = scene.check_batch(Q) if len(Q) else np.zeros(0, dtype=bool)
    return ReachabilityCell(tuple(world_T_base[:2, 3]), yaw_samples, int(len(Q)), int(valid.sum()))


def reachability_grid(planner, world_T_obj, obj_T_grasp, xs: Sequence[float], ys: Sequence[float],
                      base_z: float, yaw_samples: int = 181) -> np.ndarray:
    """Scores (len(ys), len(xs)) and solution counts for every base position (x, y, base_z), base yaw 0.
    The scene's base pose is restored afterwards."""
    scene = planner.scene
    saved = scene.world_T_base
    scores = np.zeros((len(ys), len(xs)), dtype=int)
    totals = np.zeros_like(scores)
    try:
        for iy, y in enumerate(ys):
            for ix, x in enumerate(xs):
                scene.world_T_base = make_transform((x, y, base_z))
                cell = count_reachable(planner, world_T_obj, obj_T_grasp, yaw_samples)
                scores[iy, ix], totals[iy, ix] = cell.collision_free, cell.solutions
    finally:
        scene.world_T_base = saved
    return scores, totals

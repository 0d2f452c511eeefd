"""Is the arm at its home configuration clear of an obstacle? Every trial starts there (the simulator's reset),
so an obstacle that the arm at home touches is an impossible scene, not a hard one.

The footprint checks of rovi_system.footprint keep obstacles off the robot's base (link0's cylinder), but at home
the shoulder (link2, 0.136 m off the base axis) and the upper arm reach further, below the top of a mug, a can or
the crate. The test here uses the planner's collision geometry (ur5_planner.PlanningScene, with its padding; no
pybullet) for the arm at ``ur5_dynamics.HOME_Q``.
"""
from __future__ import annotations

from typing import List, Tuple

import numpy as np

_PROBE = "home_clearance_probe"


class HomeClearance:
    """``touching(model, world_T_model)``: the arm links (and gripper) that the obstacle would touch with the arm at
    home, [] when it is clear. Built once (a collision scene of the robot alone), queried per obstacle."""

    def __init__(self, world_T_base: np.ndarray):
        import ur5_dynamics
        import ur5_planner

        self._scene = ur5_planner.PlanningScene(world_T_base=np.asarray(world_T_base, dtype=float))
        self._home_q = np.asarray(ur5_dynamics.HOME_Q, dtype=float)

    @classmethod
    def of_world(cls, world) -> "HomeClearance":
        return cls(world.robot.world_T_base)

    def touching(self, model: str, world_T_model: np.ndarray) -> List[Tuple[str, float]]:
        self._scene.add_model(_PROBE, model, np.asarray(world_T_model, dtype=float))
        try:
            contacts = self._scene.contacts(self._home_q)
        finally:
            self._scene.remove_object(_PROBE)
        return [(a if b == _PROBE else b, distance_m) for a, b, distance_m in contacts]

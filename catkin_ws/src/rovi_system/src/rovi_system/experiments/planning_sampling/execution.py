"""Joint trajectories run in bullet_sim in the planning scene: the table, the given obstacles of the world file and
the object (static, so every run sees the same scene), the robot from home, through ``bullet_sim.TrajectoryRunner``.
Used by planning_sampling and planning_interpolation."""
from __future__ import annotations

import dataclasses
from typing import Dict, List, Optional

import numpy as np


@dataclasses.dataclass
class ExecutionMetrics:
    """One trajectory run on the arm controller (in-process, contacts checked after every physics step)."""
    ok: bool                          # the controller finished the goal successfully
    error_code: int
    message: str
    executed_s: float                 # sim time from the command to the goal's end
    max_tracking_error_rad: float     # max over joints and cycles of |q_desired - q| (the controller's goal.max_error)
    max_effort_ratio: float           # max over joints and steps of |applied effort| / URDF effort limit
    saturated_cycles: int             # controller cycles with an effort clamped to its limit (any joint)
    contact_steps: Dict[str, int]     # per watched model: physics steps with a robot contact (distance <= 0)
    max_penetration_m: Dict[str, float]
    contact_links: Dict[str, List[str]] = dataclasses.field(default_factory=dict)   # robot links, per model

    @classmethod
    def from_run(cls, result) -> "ExecutionMetrics":
        """From a bullet_sim.RunResult."""
        return cls(bool(result.success), int(result.error_code), result.message, float(result.duration_s),
                   float(result.max_tracking_error_rad), float(result.max_effort_ratio), int(result.saturated_cycles),
                   dict(result.contact_steps), dict(result.max_penetration_m), dict(result.contact_links))

    def contacts(self, models) -> int:
        return int(sum(self.contact_steps.get(m, 0) for m in models))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class SimExecutor:
    """The planning scene in bullet_sim and a TrajectoryRunner on its arm controller.

    Each ``execute`` resets the world (robot at its initial joints = home, controllers restarted), puts the object
    back where ``move_object`` put it, and runs the trajectory resampled every ``sample_dt_s`` (the controller
    interpolates quintically between samples, as the pipeline sends it), watching the table, the obstacles and the
    object for robot contacts after every physics step."""

    def __init__(self, obstacles, object_model: Optional[str] = None, world_T_obj=None, sample_dt_s: float = 0.01):
        from bullet_sim import TrajectoryRunner, load_workcell  # pylint: disable=import-outside-toplevel

        self.sim = load_workcell(physics={"obstacles": True, "objects": False})
        known = set(self.sim.config.obstacle_models)
        missing = [o for o in obstacles if o not in self.sim.model_names()]
        if missing:
            self.sim.close()
            raise ValueError(f"SimExecutor: obstacles {missing} are not in the sim's world (has {sorted(known)})")
        for name in known - set(obstacles):
            if name in self.sim.model_names():
                self.sim.delete_model(name)
        self.watch = ["table", *obstacles]
        self._world_T_obj = None
        if object_model is not None:
            self._world_T_obj = np.asarray(world_T_obj if world_T_obj is not None else np.eye(4), dtype=float).copy()
            self.sim.spawn_model("object", object_model, self._world_T_obj, static=True)
            self.watch.append("object")
        self.runner = TrajectoryRunner(self.sim, sample_dt_s=sample_dt_s, check_every_steps=1)

    def move_object(self, world_T_obj) -> None:
        """Put the object at world_T_obj for the next executions (reset_world would return it to its spawn pose)."""
        self._world_T_obj = np.asarray(world_T_obj, dtype=float).copy()
        self.sim.set_model_state("object", self._world_T_obj)

    def object_pose(self) -> Optional[np.ndarray]:
        """The object's pose in the sim now (None without an object)."""
        return self.sim.get_model_state("object")[0] if self._world_T_obj is not None else None

    def execute(self, trajectory, timeout_margin_s: float = 3.0) -> ExecutionMetrics:
        """Run a ur5_planner.Trajectory (t_s, q_rad, qd_rad_s, qdd_rad_s2) from home."""
        return self.execute_samples(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s, trajectory.qdd_rad_s2,
                                    timeout_margin_s)

    def execute_samples(self, t_s, q_rad, qd_rad_s, qdd_rad_s2=None, timeout_margin_s: float = 3.0) -> ExecutionMetrics:
        """Run joint samples (t_s from 0, the first at the home joints) from home; the world is reset first."""
        self.sim.reset_world()                     # robot home, controllers restarted, models at their spawn poses
        if self._world_T_obj is not None:
            self.sim.set_model_state("object", self._world_T_obj)     # ... the object where move_object put it
        result = self.runner.run(t_s, q_rad, qd_rad_s, qdd_rad_s2, watch_models=self.watch,
                                 timeout_margin_s=timeout_margin_s)
        return ExecutionMetrics.from_run(result)

    def close(self) -> None:
        self.sim.close()

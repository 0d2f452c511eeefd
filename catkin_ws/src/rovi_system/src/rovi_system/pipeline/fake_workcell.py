"""A Workcell without physics, for unit tests of the pipeline's retry and failure paths.

``FakeWorkcell`` follows every trajectory exactly (the arm is where it was commanded, no tracking error) and plays a
``FakeScript`` of outcomes: control_msgs error codes for the next executions (a failed execution stops the arm half
way along the trajectory), jaw gaps for the next closings and for the next openings on a held object (a wedged
release), and estimates found or not for ``ScriptedEstimator``.
The object rests at its pick pose until the jaws close on it near the TCP; it then moves with the TCP until the
jaws open, and stays where they opened (``ground_truth``). Time passes by the trajectories' durations and the
waits. No physics, no sensors: the cloud is empty and the image black.
"""
from __future__ import annotations

import dataclasses
import time
from typing import List, Optional, Tuple

import numpy as np

import wsg50
from ros_utils import transforms as tf

from .perception import Estimate, Estimator
from .workcell import ExecutionResult, JointTrajectorySamples, Workcell

#: control_msgs/FollowJointTrajectoryResult.PATH_TOLERANCE_VIOLATED: the code a scripted failure uses by default.
PATH_TOLERANCE_VIOLATED = -4
HOLD_DISTANCE_M = 0.15       # closing jaws take the object when its origin (its base) is this near the TCP


@dataclasses.dataclass
class FakeScript:
    """Scripted outcomes, consumed in order; once a list is used up, everything succeeds."""
    execution_codes: List[int] = dataclasses.field(default_factory=list)   # 0: success, < 0: that failure
    grasp_widths_m: List[float] = dataclasses.field(default_factory=list)  # jaw gap after each closing
    estimates_found: List[bool] = dataclasses.field(default_factory=list)  # ScriptedEstimator, per call
    # jaw gap after each opening of the jaws on a held object; below the full stroke the object stays wedged (held)
    release_gaps_m: List[float] = dataclasses.field(default_factory=list)


class FakeWorkcell(Workcell):
    """The Workcell interface on a kinematic arm and a scripted world (see the module docstring)."""

    def __init__(self, script: Optional[FakeScript] = None, world_T_base: Optional[np.ndarray] = None,
                 object_width_m: Optional[float] = None):
        import ur5_description
        import ur5_dynamics

        if world_T_base is None:
            import rovi_models
            world_T_base = rovi_models.load_world().robot.world_T_base
        self.script = script or FakeScript()
        self._kin = ur5_dynamics
        self._world_T_base = tf.check_rigid(np.asarray(world_T_base, dtype=float), "FakeWorkcell world_T_base")
        self._home = np.asarray(ur5_description.HOME_Q_RAD, dtype=float)
        self._object_width_m = object_width_m
        self.q_rad = self._home.copy()
        self.t_s = 0.0
        self.gap_m = wsg50.jaw_gap_m(wsg50.STROKE_M, wsg50.STROKE_M)
        self.executions: List[Tuple[int, JointTrajectorySamples]] = []   # (error code, trajectory) of each call
        self._scene = None
        self._world_T_obj: Optional[np.ndarray] = None
        self._tcp_T_obj: Optional[np.ndarray] = None                    # while held

    # --- scene ---------------------------------------------------------------------------------------------------
    def reset(self, scene) -> None:
        self._scene = scene
        self.q_rad = self._home.copy()
        self.gap_m = wsg50.jaw_gap_m(wsg50.STROKE_M, wsg50.STROKE_M)
        self._world_T_obj = None if scene.world_T_obj is None else np.asarray(scene.world_T_obj, dtype=float).copy()
        self._tcp_T_obj = None

    def kinect_cloud_world(self) -> np.ndarray:
        return np.zeros((0, 3), dtype=np.float32)

    def camera_image(self) -> np.ndarray:
        return np.zeros((480, 640, 3), dtype=np.uint8)

    def joint_positions(self) -> np.ndarray:
        return self.q_rad.copy()

    def world_T_base(self) -> np.ndarray:
        return self._world_T_base.copy()

    def world_T_tcp(self, q_rad=None) -> np.ndarray:
        q = self.q_rad if q_rad is None else np.asarray(q_rad, dtype=float)
        return self._world_T_base @ np.asarray(self._kin.fwd_kin(q)) @ np.asarray(self._kin.EE_T_TCP)

    # --- motion --------------------------------------------------------------------------------------------------
    def execute(self, trajectory: JointTrajectorySamples, watch_models: Tuple[str, ...] = (),
                goal_tolerance_rad: Optional[float] = None) -> ExecutionResult:
        trajectory.validate("FakeWorkcell.execute")
        code = self.script.execution_codes.pop(0) if self.script.execution_codes else 0
        self.executions.append((code, trajectory))
        q = np.asarray(trajectory.q_rad, dtype=float)
        end = len(q) - 1 if code == 0 else len(q) // 2          # a failure stops the arm half way
        duration_s = float(trajectory.t_s[end])
        self.q_rad = q[end].copy()
        self.t_s += duration_s
        self._carry_object()
        message = "" if code == 0 else f"scripted failure (code {code})"
        return ExecutionResult(code == 0, code, message, duration_s, 0.0)

    def set_gripper_effort(self, effort_n: float, settle_s: float) -> None:
        if effort_n < 0.0:
            self.gap_m = self.script.grasp_widths_m.pop(0) if self.script.grasp_widths_m else self._held_width_m()
            if self._world_T_obj is not None and self._near_tcp():
                self._tcp_T_obj = tf.invert(self.world_T_tcp()) @ self._world_T_obj
        else:
            open_m = wsg50.jaw_gap_m(wsg50.STROKE_M, wsg50.STROKE_M)
            holding = self._tcp_T_obj is not None
            self.gap_m = self.script.release_gaps_m.pop(0) if holding and self.script.release_gaps_m else open_m
            if self.gap_m >= open_m:
                self._tcp_T_obj = None
        self.wait(settle_s)

    def finger_width_m(self) -> float:
        return float(self.gap_m)

    def wait(self, duration_s: float) -> None:
        self.t_s += max(0.0, float(duration_s))

    def sim_time_s(self) -> float:
        return self.t_s

    def ground_truth(self, model_name: str) -> Optional[np.ndarray]:
        if self._scene is None or model_name != self._scene.object_name or self._world_T_obj is None:
            return None
        return self._world_T_obj.copy()

    # --- helpers -------------------------------------------------------------------------------------------------
    def _carry_object(self) -> None:
        if self._tcp_T_obj is not None:
            self._world_T_obj = self.world_T_tcp() @ self._tcp_T_obj

    def _near_tcp(self) -> bool:
        return float(np.linalg.norm(self.world_T_tcp()[:3, 3] - self._world_T_obj[:3, 3])) <= HOLD_DISTANCE_M

    def _held_width_m(self) -> float:
        """The jaw gap on the object: ``object_width_m``, else the pipeline config's expected width."""
        if self._object_width_m is not None:
            return self._object_width_m
        if self._scene is None or self._world_T_obj is None or not self._near_tcp():
            return wsg50.MIN_GAP_M
        from .config import load_pipeline_config
        return load_pipeline_config().grasp(self._scene.object_model).width_m


class ScriptedEstimator(Estimator):
    """Returns the true pose when the workcell's script says found (default: always), else not found."""
    method = "scripted"

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        t0 = time.perf_counter()
        script = getattr(workcell, "script", None)
        found = script.estimates_found.pop(0) if script is not None and script.estimates_found else True
        world_T_obj = workcell.ground_truth(f"{model_name}1") if found else None
        if world_T_obj is None:
            return Estimate(self.method, model_name, False, np.full((4, 4), np.nan), 0.0, "scripted: not found",
                            time.perf_counter() - t0)
        return Estimate(self.method, model_name, True, world_T_obj, 1.0, "", time.perf_counter() - t0)

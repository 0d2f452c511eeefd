"""The workcell as the pipeline sees it: a small, transport-independent interface.

A backend implements ``Workcell``: the in-process one on bullet_sim (``sim_workcell.SimWorkcell``) is used by the
experiment, the demo and the tests. Ground truth (``ground_truth``) exists for evaluation only; the pipeline itself
never reads it unless run with the diagnostic ground-truth estimator, whose results are labelled as such.
"""
from __future__ import annotations

import abc
import dataclasses
from typing import Dict, List, Optional, Tuple

import numpy as np


@dataclasses.dataclass
class JointTrajectorySamples:
    """A joint trajectory to execute: times from its start (K,) [s], positions, velocities, accelerations (K, 6)."""
    t_s: np.ndarray
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    qdd_rad_s2: Optional[np.ndarray] = None

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1]) if len(self.t_s) else 0.0

    def validate(self, what: str = "trajectory") -> "JointTrajectorySamples":
        t = np.asarray(self.t_s, dtype=float)
        q = np.asarray(self.q_rad, dtype=float)
        if t.ndim != 1 or len(t) < 1 or q.shape != (len(t), 6):
            raise ValueError(f"{what}: expected t_s (K,) and q_rad (K, 6), got {t.shape} and {q.shape}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(t))):
            raise ValueError(f"{what}: contains NaN or inf")
        if t[0] <= 0.0 or np.any(np.diff(t) <= 0.0):
            raise ValueError(f"{what}: times must start after 0 and increase strictly")
        return self


@dataclasses.dataclass
class Contact:
    """A robot link touching a workcell model during an execution."""
    robot_link: str
    model: str
    t_s: float
    depth_m: float


@dataclasses.dataclass
class ExecutionResult:
    """Outcome of one trajectory execution. ``error_code`` follows control_msgs (0 success, < 0 failure)."""
    success: bool
    error_code: int
    message: str
    duration_s: float                  # sim time from the command to the end
    max_tracking_error_rad: float
    contacts: List[Contact] = dataclasses.field(default_factory=list)


class Workcell(abc.ABC):
    """What the pipeline needs from the workcell. All poses are world-frame 4x4 transforms."""

    @abc.abstractmethod
    def reset(self, scene) -> None:
        """Put the workcell into ``scene`` (a ``rovi_system.pipeline.scene.SceneSetup``): the robot at home with the
        gripper open, the obstacles at their poses and the object (if any) resting at its pick pose."""

    @abc.abstractmethod
    def kinect_cloud_world(self) -> np.ndarray:
        """A fresh Kinect cloud, (N, 3) float32 in the world frame (invalid points dropped)."""

    @abc.abstractmethod
    def camera_image(self) -> np.ndarray:
        """A fresh image of the top camera, (H, W, 3) uint8 RGB."""

    @abc.abstractmethod
    def joint_positions(self) -> np.ndarray:
        """The arm's joints (6,) [rad]."""

    @abc.abstractmethod
    def world_T_base(self) -> np.ndarray:
        """The robot base (link0) in the world."""

    @abc.abstractmethod
    def execute(self, trajectory: JointTrajectorySamples, watch_models: Tuple[str, ...] = (),
                goal_tolerance_rad: Optional[float] = None) -> ExecutionResult:
        """Run a joint trajectory to its end (blocking); report tracking and the robot's contacts with the
        ``watch_models``. ``goal_tolerance_rad`` overrides the controller's goal tolerance (e.g. with a payload)."""

    @abc.abstractmethod
    def set_gripper_effort(self, effort_n: float, settle_s: float) -> None:
        """Command the jaw effort [N] (negative closes) and let ``settle_s`` of sim time pass."""

    def set_release_contact(self, releasing: bool) -> None:
        """Simulation backends: switch the jaw-object contacts to their release settings (``releasing``) or back to
        the holding ones before a grasp. A real workcell has nothing to switch (the default does nothing)."""

    @abc.abstractmethod
    def finger_width_m(self) -> float:
        """The jaw gap [m] (0.002 + q_r + q_l)."""

    @abc.abstractmethod
    def wait(self, duration_s: float) -> None:
        """Let ``duration_s`` of sim time pass with the arm holding still."""

    @abc.abstractmethod
    def sim_time_s(self) -> float:
        """The workcell's clock [s]."""

    @abc.abstractmethod
    def ground_truth(self, model_name: str) -> Optional[np.ndarray]:
        """EVALUATION ONLY: the true world_T_model, or None if the model is not in the scene."""

    def close(self) -> None:
        """Release the backend's resources."""

    def stats(self) -> Dict[str, float]:
        """Backend counters for the logs (e.g. physics steps, render time)."""
        return {}

"""JointEffortController: one effort command [N] for both WSG50 jaws, rate limited, with a centring coupling.

Each cycle the applied effort u moves toward the commanded effort by at most ``effort_rate_max_n_per_s`` · dt
(the real period, not a hard-coded 1 ms), so a full grasp/release swing of 20 N takes 0.4 s. Both jaws get u
(negative closes), plus a small spring-damper on their difference that keeps the jaws symmetric about the gripper
centre, as the real WSG50's single drive does:

    τ_r = u − k (q_r − q_l) − c (q̇_r − q̇_l),   τ_l = u + k (q_r − q_l) + c (q̇_r − q̇_l)

The coupling is internal (it sums to zero), so the net squeeze on a held object is still |u|.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from rovi_control.controller_interface import CommandBuffer, Controller

from . import FINGER_JOINT_NAMES


@dataclass
class JointEffortControllerConfig:
    joint_names: list = field(default_factory=lambda: list(FINGER_JOINT_NAMES))
    grasp_effort_n: float = -10.0
    release_effort_n: float = 10.0
    effort_rate_max_n_per_s: float = 50.0
    initial_effort_n: float = 0.0        # the applied and commanded effort when the controller starts
    symmetry_stiffness_n_per_m: float = 2000.0
    symmetry_damping_n_s_per_m: float = 20.0
    effort_limit_n: float = 0.0          # <= 0: the URDF effort limit of the joints

    def validate(self):
        if len(self.joint_names) != 2 or len(set(self.joint_names)) != 2:
            raise ValueError(f"joint_names must name the two jaw joints, got {self.joint_names}")
        if self.effort_rate_max_n_per_s <= 0:
            raise ValueError(f"effort_rate_max_n_per_s must be > 0, got {self.effort_rate_max_n_per_s}")
        if self.symmetry_stiffness_n_per_m < 0 or self.symmetry_damping_n_s_per_m < 0:
            raise ValueError("symmetry stiffness and damping must be >= 0")


class JointEffortController(Controller):
    """Type ``wsg50/JointEffortController`` (effort interface)."""
    ros_interface = "wsg50.ros_interface:EffortControllerRos"

    def _init(self, hardware, config):
        cfg = self._load_joints(JointEffortControllerConfig, config, hardware)
        urdf_limit = float(np.min(self._g.effort_limit))
        self.effort_limit_n = urdf_limit if cfg.effort_limit_n <= 0 else min(cfg.effort_limit_n, urdf_limit)
        if abs(cfg.initial_effort_n) > self.effort_limit_n:
            return False, f"initial_effort_n {cfg.initial_effort_n} exceeds the effort limit {self.effort_limit_n}"
        self._cmd = CommandBuffer(cfg.initial_effort_n)
        self._target = cfg.initial_effort_n
        self.applied_effort_n = cfg.initial_effort_n
        self._k_sym = float(cfg.symmetry_stiffness_n_per_m)
        self._d_sym = float(cfg.symmetry_damping_n_s_per_m)
        return True, ""

    def command(self, effort_n):
        """Set the effort [N] for both jaws (negative closes); clamped to the effort limit. Any thread."""
        e = float(effort_n)
        if not math.isfinite(e):
            raise ValueError(f"{self.name}: effort must be finite, got {effort_n!r}")
        self._cmd.write(max(-self.effort_limit_n, min(self.effort_limit_n, e)))

    def grasp(self):
        self.command(self.config.grasp_effort_n)

    def release(self):
        self.command(self.config.release_effort_n)

    @property
    def commanded_effort_n(self):
        return self._target

    def _starting(self, t_s):
        self._cmd.reset(self.config.initial_effort_n)
        self._target = self.config.initial_effort_n
        self.applied_effort_n = self.config.initial_effort_n

    def _stopping(self, t_s):
        self._g.set_command(0.0)

    def _update(self, t_s, dt_s):
        value, new = self._cmd.read()
        if new:
            self._target = value
        step = self.config.effort_rate_max_n_per_s * dt_s
        u = self.applied_effort_n + max(-step, min(step, self._target - self.applied_effort_n))
        self.applied_effort_n = u
        q0, q1 = self._g.position.tolist()        # Python floats: cheaper than numpy scalars in this loop
        qd0, qd1 = self._g.velocity.tolist()
        coupling = self._k_sym * (q0 - q1) + self._d_sym * (qd0 - qd1)
        self._g.set_command((u - coupling, u + coupling))

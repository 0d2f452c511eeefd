"""JointEffortController: one effort command [N] for both WSG50 jaws, rate limited, with a centring coupling, and a
width mode (``command_width``: target gap, speed, max force; see ``wsg50.width_control``) that makes that effort.

Each cycle the applied effort u moves toward the commanded effort by at most ``effort_rate_max_n_per_s`` · dt
(the real period, not a hard-coded 1 ms), so a full grasp/release swing of 20 N takes 0.4 s. Both jaws get u
(negative closes), plus a small spring-damper on their difference that keeps the jaws symmetric about the gripper
centre, as the real WSG50's single drive does:

    τ_r = u − k (q_r − q_l) − c (q̇_r − q̇_l),   τ_l = u + k (q_r − q_l) + c (q̇_r − q̇_l)

The coupling is internal (it sums to zero), so the net squeeze on a held object is still |u|.

Effort mode (``command``, ``grasp``, ``release``) is what the in-process pipeline uses; width mode (with the
drive's own, faster effort rate limit: see ``wsg50.width_control``) is what a
GripperCommand action or the WSG50 driver's move/grasp/release services ask for. Either kind of command replaces the
other. :meth:`JointEffortController.status` reports the gap, the applied effort and, in width mode, reached/stalled.
"""
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rovi_control.controller_interface import CommandBuffer, Controller

from . import FINGER_JOINT_NAMES, MIN_GAP_M, STROKE_M, jaw_gap_m
from .width_control import WidthControlConfig, WidthServo

EFFORT_MODE = "effort"
WIDTH_MODE = "width"


class GripperStatus(NamedTuple):
    """The gripper after one control cycle. ``command_id``: the last command the loop has taken (the value
    ``command``/``command_width`` returned); target, reached and stalled belong to a width command (NaN/False in
    effort mode)."""
    command_id: int
    mode: str
    t_s: float
    gap_m: float
    gap_velocity_mps: float
    effort_n: float              # applied per-jaw effort (positive opens)
    target_m: float
    reached: bool
    stalled: bool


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
    width: WidthControlConfig = field(default_factory=WidthControlConfig)
    # used only by wsg50.ros_interface: the namespace of gripper_cmd (control_msgs/GripperCommand) and command
    # ("" = the controller's name), that of the WSG50 driver's move/grasp/release services, and the sim time a
    # width command may take beyond its expected duration before the action or service reports a timeout;
    # allow_stalling: a GripperCommand that stalls on an object succeeds (false: aborts, gripper_action_controller's
    # default; a gripper that grasps wants true)
    ros_namespace: str = ""
    wsg_50_namespace: str = "/wsg_50_driver"
    command_timeout_margin_s: float = 2.0
    allow_stalling: bool = True

    def validate(self):
        if len(self.joint_names) != 2 or len(set(self.joint_names)) != 2:
            raise ValueError(f"joint_names must name the two jaw joints, got {self.joint_names}")
        if self.effort_rate_max_n_per_s <= 0:
            raise ValueError(f"effort_rate_max_n_per_s must be > 0, got {self.effort_rate_max_n_per_s}")
        if self.symmetry_stiffness_n_per_m < 0 or self.symmetry_damping_n_s_per_m < 0:
            raise ValueError("symmetry stiffness and damping must be >= 0")
        if self.command_timeout_margin_s < 0:
            raise ValueError(f"command_timeout_margin_s must be >= 0, got {self.command_timeout_margin_s}")


class JointEffortController(Controller):
    """Type ``wsg50/JointEffortController`` (effort interface)."""
    ros_interface = "wsg50.ros_interface:EffortControllerRos"

    def _init(self, hardware, config):
        cfg = self._load_joints(JointEffortControllerConfig, config, hardware)
        urdf_limit = float(np.min(self._g.effort_limit))
        self.effort_limit_n = urdf_limit if cfg.effort_limit_n <= 0 else min(cfg.effort_limit_n, urdf_limit)
        if abs(cfg.initial_effort_n) > self.effort_limit_n:
            return False, f"initial_effort_n {cfg.initial_effort_n} exceeds the effort limit {self.effort_limit_n}"
        if cfg.width.default_force_n > self.effort_limit_n:
            return False, (f"width/default_force_n {cfg.width.default_force_n} exceeds the effort limit "
                           f"{self.effort_limit_n}")
        self.min_gap_m, self.max_gap_m = MIN_GAP_M, MIN_GAP_M + 2.0 * STROKE_M
        self._servo = WidthServo(cfg.width)
        self._width_rate = float(cfg.width.effort_rate_max_n_per_s)
        self._cmd = CommandBuffer()
        self._k_sym = float(cfg.symmetry_stiffness_n_per_m)
        self._d_sym = float(cfg.symmetry_damping_n_s_per_m)
        self._reset_effort_mode(0.0)
        return True, ""

    def _reset_effort_mode(self, t_s):
        self._cmd.reset()
        self._mode = EFFORT_MODE
        self._target = self.config.initial_effort_n
        self.applied_effort_n = self.config.initial_effort_n
        self._command_id = self._cmd.current_seq
        self._status = GripperStatus(self._command_id, EFFORT_MODE, t_s, math.nan, 0.0, self.applied_effort_n,
                                     math.nan, False, False)

    def command(self, effort_n):
        """Set the effort [N] for both jaws (negative closes); clamped to the effort limit. Any thread.
        Returns the command id."""
        e = float(effort_n)
        if not math.isfinite(e):
            raise ValueError(f"{self.name}: effort must be finite, got {effort_n!r}")
        return self._cmd.write((EFFORT_MODE, max(-self.effort_limit_n, min(self.effort_limit_n, e))))

    def command_width(self, target_gap_m, speed_mps=0.0, max_force_n=0.0):
        """Move the jaws to the pad-to-pad gap ``target_gap_m`` [m] at ``speed_mps`` [m/s], squeezing or pushing
        with at most ``max_force_n`` [N] per jaw (0: the configured defaults). A target beyond the stroke means
        "as far as it goes" and is clamped to [min_gap_m, max_gap_m] (e.g. 0 closes fully). Any thread; returns the
        command id. Raises ValueError naming the value when it is not finite or a speed/force is out of range."""
        target, speed, force = self.width_command(target_gap_m, speed_mps, max_force_n)
        return self._cmd.write((WIDTH_MODE, (target, speed, force)))

    def width_command(self, target_gap_m, speed_mps=0.0, max_force_n=0.0):
        """``(target_gap_m, speed_mps, max_force_n)`` as :meth:`command_width` will run it (defaults filled in,
        target clamped); raises ValueError as it does."""
        w = self.config.width
        target, speed, force = float(target_gap_m), float(speed_mps), float(max_force_n)
        speed = w.default_speed_mps if speed == 0.0 else speed
        force = w.default_force_n if force == 0.0 else force
        if not math.isfinite(target):
            raise ValueError(f"{self.name}: target gap must be finite, got {target_gap_m!r}")
        if not (math.isfinite(speed) and 0.0 < speed <= w.max_speed_mps):
            raise ValueError(f"{self.name}: speed {speed_mps!r} m/s is outside (0, {w.max_speed_mps}] m/s")
        if not (math.isfinite(force) and 0.0 < force <= self.effort_limit_n):
            raise ValueError(f"{self.name}: max force {max_force_n!r} N is outside (0, {self.effort_limit_n}] N")
        return min(max(target, self.min_gap_m), self.max_gap_m), speed, force

    def expected_duration_s(self, from_gap_m, target_gap_m, speed_mps, max_force_n):
        """Sim time a width command should take at most without obstruction: the travel at the speed, the
        acceleration and braking, building up the force (at kp · speed against a part) and the stall detection."""
        w = self.config.width
        force_rate = min(w.effort_rate_max_n_per_s, w.kp_n_per_m * speed_mps)
        return (abs(target_gap_m - from_gap_m) / speed_mps + speed_mps / w.acceleration_mps2
                + 2.0 * self.effort_limit_n / w.effort_rate_max_n_per_s + max_force_n / force_rate + w.stall_time_s)

    def grasp_part(self, width_m, speed_mps=0.0, force_n=0.0):
        """Close on a part about ``width_m`` [m] wide (as the WSG50's grasp command) with ``force_n`` [N] per jaw
        (0: the default): the target lies ``width/grasp_overtravel_m`` (at least 2 force / kp) inside the part, so
        the PD saturates there and the jaws stall on it with that force. Reached instead of stalled means no part
        was there. Returns the command id."""
        w, cfg = float(width_m), self.config.width
        if not math.isfinite(w):
            raise ValueError(f"{self.name}: grasp width must be finite, got {width_m!r}")
        force = cfg.default_force_n if float(force_n) == 0.0 else float(force_n)
        overtravel = max(cfg.grasp_overtravel_m, 2.0 * abs(force) / cfg.kp_n_per_m)
        return self.command_width(max(self.min_gap_m, w - overtravel), speed_mps, force_n)

    def status(self):
        """The :class:`GripperStatus` after the last control cycle. Any thread."""
        return self._status

    def grasp(self):
        """Effort mode: squeeze with ``grasp_effort_n``. Returns the command id."""
        return self.command(self.config.grasp_effort_n)

    def release(self):
        """Effort mode: open with ``release_effort_n``. Returns the command id."""
        return self.command(self.config.release_effort_n)

    @property
    def commanded_effort_n(self):
        return self._target

    def _starting(self, t_s):
        self._reset_effort_mode(t_s)

    def _stopping(self, t_s):
        self._g.set_command(0.0)

    def _take_command(self, gap_m, t_s):
        (mode, value), _ = self._cmd.read()
        self._command_id, self._mode = self._cmd.current_seq, mode
        if mode == EFFORT_MODE:
            self._target = value
        else:
            self._servo.start(gap_m, *value)

    def _update(self, t_s, dt_s):
        q0, q1 = self._g.position.tolist()        # Python floats: cheaper than numpy scalars in this loop
        qd0, qd1 = self._g.velocity.tolist()
        gap, gap_velocity = jaw_gap_m(q0, q1), qd0 + qd1
        if self._cmd.has_pending:
            self._take_command(gap, t_s)
        width_mode = self._mode == WIDTH_MODE
        if width_mode:
            self._target = self._servo.force(gap, gap_velocity, self.applied_effort_n, dt_s)
        step = (self._width_rate if width_mode else self.config.effort_rate_max_n_per_s) * dt_s
        u = self.applied_effort_n + max(-step, min(step, self._target - self.applied_effort_n))
        self.applied_effort_n = u
        coupling = self._k_sym * (q0 - q1) + self._d_sym * (qd0 - qd1)
        self._g.set_command((u - coupling, u + coupling))
        s = self._servo
        self._status = GripperStatus(self._command_id, self._mode, t_s, gap, gap_velocity, u,
                                     s.target_m if width_mode else math.nan, width_mode and s.reached,
                                     width_mode and s.stalled)

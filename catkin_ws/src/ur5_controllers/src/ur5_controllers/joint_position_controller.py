"""JointPositionController: computed-torque joint position control of the UR5 in the physics loop.

    τ = M(q) (q̈d + Kd (q̇d − q̇) + Kp (qd − q)) + C(q, q̇) q̇ + g(q)

evaluated as one recursive Newton-Euler call ``dynamics.inverse_dynamics(q, q̇, a)`` with the commanded acceleration
a = q̈d + Kd ė_v + Kp e (``ur5_dynamics``, gripper payload included). The joints' viscous damping D q̇ (URDF
``<dynamics damping>``, which the simulated joints have) is added when ``damping_compensation`` is on, so the model
matches the plant; without it a 1 rad/s motion of joints 1-3 (D = 2 N·m·s/rad) lags by several mrad. With an exact model the error obeys
ë + Kd ė + Kp e = 0 per joint: Kp = 800, Kd = 200 give real poles at −Kd/2 ± sqrt(Kd²/4 − Kp) = −4.10 and
−195.9 rad/s. Efforts are clamped to the URDF limits and saturation is counted.

The desired state comes from a set-point (``command_setpoint``) or a trajectory (``command_trajectory``), both via
a double buffer read once per cycle; trajectories are interpolated in the loop (see ``ur5_controllers.trajectory``).
"""
import importlib
import operator
from dataclasses import dataclass, field

import numpy as np
import ur5_description
from ros_utils.params import load_config

from rovi_control.controller_interface import CommandBuffer, Controller

from . import trajectory as tj

class _SamplesAhead:
    """The trajectory's desired states for the next ``BLOCK`` cycles, sampled in one vectorised call.

    The desired state depends only on time, so sampling ahead changes nothing but the cost (~20 numpy calls per
    cycle become one copy). Cycle times are predicted as integer multiples of dt_s, exactly as the simulator
    computes them; a cycle at any other time re-samples from there.
    """
    BLOCK = 64

    def __init__(self):
        self.clear()

    def clear(self):
        self._t = ()
        self._i = 0

    def next(self, trajectory, t0_s, t_s, dt_s, desired_out):
        """Write the desired [q; q̇; q̈] at sim time ``t_s`` into ``desired_out``; True once past the end."""
        i = self._i
        if i >= len(self._t) or self._t[i] != t_s:
            steps = np.arange(self.BLOCK)
            times = (round(t_s / dt_s) + steps) * dt_s
            if times[0] != t_s:
                times = t_s + steps * dt_s
            self._pva, self._past_end = trajectory.sample_many(times - t0_s)
            self._t = times.tolist()
            i = 0
        desired_out[:] = self._pva[i]
        self._i = i + 1
        return self._past_end[i]


UR5_JOINTS = list(ur5_description.ARM_JOINT_NAMES)


@dataclass
class JointConstraint:
    trajectory: float = 0.1     # path tolerance on |qd - q| [rad]; <= 0 disables
    goal: float = 0.01          # goal tolerance on |q_final - q| [rad]; <= 0 disables


@dataclass
class JointPositionControllerConfig:
    joint_names: list = field(default_factory=lambda: list(UR5_JOINTS))
    kp: float = 800.0                          # [1/s²] default for every joint
    kd: float = 200.0                          # [1/s]
    gains: dict = field(default_factory=dict)  # per joint overrides: {joint: {p: .., d: ..}}
    dynamics: str = "ur5_dynamics"             # a module with inverse_dynamics(q, qd, qdd) -> (n,)
    damping_compensation: bool = True          # add the joints' viscous damping D q̇ (from the URDF) to τ
    state_publish_rate_hz: float = 50.0
    goal_time: float = 0.5                     # [s] allowed past the trajectory end to meet goal tolerances
    stopped_velocity_tolerance: float = 0.05   # [rad/s] at the goal; <= 0 disables
    # an empty trajectory stops the arm: from its measured state to rest in this time [s] (0: hold where it is),
    # as joint_trajectory_controller's stop_trajectory_duration
    stop_trajectory_duration: float = 0.0
    # every joint's path (trajectory) and goal tolerances [rad] (<= 0 disables), unless constraints/<joint> says
    # otherwise: {joint: {trajectory: .., goal: ..}} (so a config need not name the joints to set them)
    default_constraint: JointConstraint = field(default_factory=JointConstraint)
    constraints: dict = field(default_factory=dict)
    # ROS names (used only by ur5_controllers.ros_interface): the namespace of follow_joint_trajectory, state and
    # command; "" = the controller's name (e.g. "scaled_pos_joint_traj_controller" for ur_robot_driver's names)
    ros_namespace: str = ""

    def validate(self):
        if len(self.joint_names) == 0 or len(set(self.joint_names)) != len(self.joint_names):
            raise ValueError(f"joint_names must be a non-empty list of distinct names, got {self.joint_names}")
        unknown = (set(self.gains) | set(self.constraints)) - set(self.joint_names)
        if unknown:
            raise ValueError(f"gains/constraints for unknown joints {sorted(unknown)}")
        if self.state_publish_rate_hz <= 0:
            raise ValueError(f"state_publish_rate_hz must be > 0, got {self.state_publish_rate_hz}")
        if not 0.0 <= self.stop_trajectory_duration <= 10.0:
            raise ValueError(f"stop_trajectory_duration must be in [0, 10] s, got {self.stop_trajectory_duration}")


@dataclass
class ControllerStateSample:
    """The controller's state at one instant, in its joint order (positions [rad], velocities [rad/s])."""
    t_s: float
    joint_names: list
    desired_position: np.ndarray
    desired_velocity: np.ndarray
    desired_acceleration: np.ndarray
    actual_position: np.ndarray
    actual_velocity: np.ndarray
    effort: np.ndarray
    saturated: np.ndarray                      # bool per joint: effort clamped in this cycle


class JointPositionController(Controller):
    """Type ``ur5_controllers/JointPositionController`` (effort interface)."""
    ros_interface = "ur5_controllers.ros_interface:TrajectoryControllerRos"

    def _init(self, hardware, config):
        cfg = self._load_joints(JointPositionControllerConfig, config, hardware)
        n = len(cfg.joint_names)
        self.kp = np.full(n, cfg.kp)
        self.kd = np.full(n, cfg.kd)
        for j, gains in cfg.gains.items():
            i = cfg.joint_names.index(j)
            unknown = set(gains) - {"p", "d"}
            if unknown:
                return False, f"gains/{j}: unknown key(s) {sorted(unknown)} (use p, d)"
            self.kp[i] = float(gains.get("p", self.kp[i]))
            self.kd[i] = float(gains.get("d", self.kd[i]))
        if np.any(self.kp <= 0) or np.any(self.kd <= 0):
            return False, f"gains must be > 0 (kp {self.kp.tolist()}, kd {self.kd.tolist()})"
        self.path_tolerance = np.full(n, cfg.default_constraint.trajectory)
        self.goal_tolerance = np.full(n, cfg.default_constraint.goal)
        for j, c in cfg.constraints.items():
            jc = load_config(JointConstraint, c, f"{self.name}/constraints/{j}")
            i = cfg.joint_names.index(j)
            self.path_tolerance[i], self.goal_tolerance[i] = jc.trajectory, jc.goal
        try:
            dyn = importlib.import_module(cfg.dynamics)
        except ImportError as e:
            return False, f"cannot import dynamics module '{cfg.dynamics}': {e}"
        self._inverse_dynamics = dyn.inverse_dynamics
        # One C++ call for the whole law when the dynamics module offers it (ur5_dynamics does).
        self._computed_torque = getattr(dyn, "computed_torque", None)
        self._effort_limit = self._g.effort_limit.copy()
        self._damping = self._g.damping.copy() if cfg.damping_compensation else None
        self._damping_or_zero = self._damping if self._damping is not None else np.zeros(n)
        # the desired [q; q̇; q̈] as one (3, n) array, so a trajectory sample is copied in with one assignment
        self._desired = np.zeros((3, n))
        self._q_d, self._qd_d, self._qdd_d = self._desired
        self._ahead = _SamplesAhead()
        self._tau = np.zeros(n)
        self._tau_out = np.zeros(n)
        self._any_saturated = False
        self._a = np.zeros(n)
        self._tmp = np.zeros(n)
        self._err = np.zeros(n)
        self._min_effort_limit = float(self._effort_limit.min())
        self.saturated = np.zeros(n, dtype=bool)
        self.saturation_count = np.zeros(n, dtype=np.int64)   # cycles with the effort clamped, per joint
        self._cmd = CommandBuffer()
        self._goal = None
        self._scheduled = None       # a goal whose start time is still ahead: the current one runs until then
        self._goal_t0 = 0.0
        self._goal_end_deadline = 0.0
        self._period = 1.0 / cfg.state_publish_rate_hz
        self._next_state_t = 0.0
        self._sink = None
        self.latest_state = None
        return True, ""

    # --- commands (any thread) --------------------------------------------------------------------------------
    def command_setpoint(self, q, qd=None, qdd=None):
        """Hold the desired state (q [rad], q̇ [rad/s], q̈ [rad/s²]); cancels a running trajectory (PREEMPTED)."""
        n = len(self.joint_names)
        vecs = []
        for what, v in (("q", q), ("qd", qd), ("qdd", qdd)):
            a = np.zeros(n) if v is None or len(v) == 0 else np.asarray(v, dtype=float).reshape(-1)
            if a.shape != (n,) or not np.all(np.isfinite(a)):
                raise ValueError(f"{self.name}: set-point {what} needs {n} finite values, got {np.asarray(v).tolist()}")
            vecs.append(a.copy())
        if np.any(vecs[0] < self._g.lower) or np.any(vecs[0] > self._g.upper):
            raise ValueError(f"{self.name}: set-point {vecs[0].tolist()} is outside the joint limits")
        self._cmd.write(("setpoint", vecs))

    def validate_trajectory(self, joint_names, times_s, positions, velocities=(), accelerations=()):
        """Return a JointTrajectory in this controller's joint order, or raise TrajectoryError (with .code)."""
        K = len(times_s)
        velocities = [[]] * K if velocities is None or len(velocities) == 0 else velocities
        accelerations = [[]] * K if accelerations is None or len(accelerations) == 0 else accelerations
        return tj.trajectory_from_points(joint_names, times_s, positions, velocities, accelerations,
                                         self.joint_names, self._g.lower, self._g.upper, self._g.velocity_limit)

    def make_goal(self, trajectory, path_tolerance=None, goal_tolerance=None, goal_velocity_tolerance=None,
                  goal_time_tolerance_s=None, start_time_s=None):
        """A TrajectoryGoal with this controller's default tolerances where none are given."""
        cfg = self.config
        n = len(self.joint_names)
        return tj.TrajectoryGoal(
            trajectory,
            self.path_tolerance if path_tolerance is None else path_tolerance,
            self.goal_tolerance if goal_tolerance is None else goal_tolerance,
            np.full(n, cfg.stopped_velocity_tolerance) if goal_velocity_tolerance is None else goal_velocity_tolerance,
            cfg.goal_time if goal_time_tolerance_s is None else goal_time_tolerance_s,
            start_time_s)

    def command_trajectory(self, goal):
        """Execute a TrajectoryGoal; wait on ``goal.done``. Replace semantics of joint_trajectory_controller: the
        running trajectory goes on until the new one's start time (``goal.start_time_s``; None: now), then the new
        one takes over from the desired state there (a start time in the past drops the points before now). A
        goal that was waiting for its start time is replaced (PREEMPTED)."""
        self._cmd.write(("goal", goal))

    def command_stop(self):
        """Stop (an empty trajectory): end the running and any waiting goal (PREEMPTED) and bring the arm to rest
        from its measured state within ``stop_trajectory_duration`` (0: hold the measured position)."""
        self._cmd.write(("stop", None))

    def set_state_sink(self, sink):
        """``sink(ControllerStateSample)`` is called from the physics thread at ``state_publish_rate_hz``."""
        self._sink = sink

    @property
    def setpoint(self):
        return self._q_d.copy()

    # --- lifecycle --------------------------------------------------------------------------------------------
    def _starting(self, t_s):
        self._q_d[:] = self._g.position
        self._qd_d[:] = 0.0
        self._qdd_d[:] = 0.0
        self._cmd.reset()
        self._finish_goal(tj.PREEMPTED, "controller restarted")
        self._finish_scheduled(tj.PREEMPTED, "controller restarted")
        self._next_state_t = t_s

    def _stopping(self, t_s):
        self._finish_goal(tj.PREEMPTED, "controller stopped")
        self._finish_scheduled(tj.PREEMPTED, "controller stopped")
        self._g.set_command(0.0)

    def _finish_goal(self, code, message=""):
        if self._goal is not None:
            self._goal.finish(code, message)
            self._goal = None

    def _finish_scheduled(self, code, message=""):
        if self._scheduled is not None:
            self._scheduled.finish(code, message)
            self._scheduled = None

    def _take_command(self, t_s):
        cmd, new = self._cmd.read()
        if not new:
            return
        kind, value = cmd
        if kind == "setpoint":
            self._finish_scheduled(tj.PREEMPTED, "preempted by a set-point")
            self._finish_goal(tj.PREEMPTED, "preempted by a set-point")
            self._q_d[:], self._qd_d[:], self._qdd_d[:] = value
        elif kind == "stop":
            self._finish_scheduled(tj.PREEMPTED, "stopped (empty trajectory)")
            self._finish_goal(tj.PREEMPTED, "stopped (empty trajectory)")
            self._stop_from_measured(t_s)
        else:
            self._finish_scheduled(tj.PREEMPTED, "replaced by a newer trajectory")
            goal = value
            if goal.start_time_s is not None and goal.start_time_s > t_s:
                self._scheduled = goal          # the running trajectory goes on until its start time
            else:
                self._start_goal(goal, t_s)

    def _start_goal(self, goal, t_s):
        """Make ``goal`` the running one from the desired state at ``t_s`` (its start time or later)."""
        self._finish_goal(tj.PREEMPTED, "preempted by a new trajectory")
        t0 = t_s if goal.start_time_s is None else goal.start_time_s
        try:
            goal.trajectory.build(self._q_d, self._qd_d, self._qdd_d, t0_s=t_s - t0)
        except tj.TrajectoryError as e:       # every point already past: the current desired state holds
            goal.finish(e.code, str(e))
            self._qd_d[:] = 0.0
            self._qdd_d[:] = 0.0
            return
        self._goal_t0 = t0
        self._ahead.clear()
        self._goal_end_deadline = t0 + goal.trajectory.duration_s + goal.goal_time_tolerance_s
        self._goal = goal

    def _stop_from_measured(self, t_s):
        q, qd = np.array(self._g.position), np.array(self._g.velocity)
        T = self.config.stop_trajectory_duration
        if T <= 0.0:
            self._q_d[:], self._qd_d[:], self._qdd_d[:] = q, 0.0, 0.0
            return
        # where a cubic from (q, q̇) to rest in T ends when it is the first half of one from (q, q̇) to (q, -q̇) in
        # 2T (joint_trajectory_controller's stop trajectory): q + q̇ T / 2, at rest
        q_end = np.clip(q + 0.5 * T * qd, self._g.lower, self._g.upper)
        n = len(q)
        stop = tj.JointTrajectory([T], [q_end], [np.zeros(n)])
        self._q_d[:], self._qd_d[:], self._qdd_d[:] = q, qd, 0.0
        self._start_goal(self.make_goal(stop, np.zeros(n), np.zeros(n), np.zeros(n), 0.0), t_s)

    def _track_goal(self, t_s, dt_s, q, qd):
        goal = self._goal
        if goal.done.is_set():       # ended from outside (preempted by a goal that starts later): just follow it
            if self._ahead.next(goal.trajectory, self._goal_t0, t_s, dt_s, self._desired):
                self._goal = None
            return
        if goal._cancel:
            self._finish_goal(tj.PREEMPTED, "cancelled")
            self._qd_d[:] = 0.0          # stop where the desired state is now
            self._qdd_d[:] = 0.0
            return
        past_end = self._ahead.next(goal.trajectory, self._goal_t0, t_s, dt_s, self._desired)
        err = self._err
        np.subtract(self._q_d, q, out=err)
        np.abs(err, out=err)
        np.maximum(goal.max_error_per_joint, err, out=goal.max_error_per_joint)
        if not past_end:
            # in Python floats: for 6 joints this is several times cheaper than a numpy reduction
            if goal.checks_path and max(map(operator.sub, err.tolist(), goal.path_limit_list)) > 0.0:
                j = int(np.argmax(err > goal.path_limit))
                self._finish_goal(tj.PATH_TOLERANCE_VIOLATED,
                                  f"{self.joint_names[j]}: error {err[j]:.4g} rad > path tolerance "
                                  f"{goal.path_tolerance[j]:.4g} at t = {t_s - self._goal_t0:.3f} s")
                self._q_d[:] = q          # hold where the arm is
                self._qd_d[:] = 0.0
                self._qdd_d[:] = 0.0
            return
        ok_pos = (goal.goal_tolerance <= 0) | (err <= goal.goal_tolerance)
        ok_vel = (goal.goal_velocity_tolerance <= 0) | (np.abs(qd) <= goal.goal_velocity_tolerance)
        if ok_pos.all() and ok_vel.all():
            self._finish_goal(tj.SUCCESSFUL, "")
        elif t_s > self._goal_end_deadline:
            j = int(np.argmax(~(ok_pos & ok_vel)))
            self._finish_goal(tj.GOAL_TOLERANCE_VIOLATED,
                              f"{self.joint_names[j]}: error {err[j]:.4g} rad, velocity {qd[j]:.4g} rad/s not within "
                              f"the goal tolerances {goal.goal_tolerance[j]:.4g} / "
                              f"{goal.goal_velocity_tolerance[j]:.4g} after goal_time")

    def _update(self, t_s, dt_s):
        if self._cmd._has_pending:
            self._take_command(t_s)
        scheduled = self._scheduled
        if scheduled is not None:
            if scheduled._cancel:
                self._finish_scheduled(tj.PREEMPTED, "cancelled")
            elif t_s + 0.5 * dt_s >= scheduled.start_time_s:
                self._scheduled = None
                self._start_goal(scheduled, max(t_s, scheduled.start_time_s))
        g = self._g
        q, qd = g.position, g.velocity
        if self._goal is not None:
            self._track_goal(t_s, dt_s, q, qd)
        if self._computed_torque is not None:
            tau = self._tau_out
            if self._computed_torque(q, qd, self._q_d, self._qd_d, self._qdd_d, self.kp, self.kd,
                                     self._damping_or_zero, self._effort_limit, tau):
                np.greater_equal(np.abs(tau), self._effort_limit, out=self.saturated)
                self.saturation_count += self.saturated
                self._any_saturated = True
            elif self._any_saturated:
                self.saturated[:] = False
                self._any_saturated = False
            g.set_command(tau)
            self._tau = tau
            self._maybe_publish_state(t_s, dt_s, q, qd)
            return
        a, tmp = self._a, self._tmp
        np.subtract(self._q_d, q, out=a)            # a = q̈d + Kd (q̇d − q̇) + Kp (qd − q), in place
        a *= self.kp
        np.subtract(self._qd_d, qd, out=tmp)
        tmp *= self.kd
        a += tmp
        a += self._qdd_d
        tau = self._inverse_dynamics(q, qd, a)
        if self._damping is not None:
            np.multiply(self._damping, qd, out=tmp)
            tau += tmp
        lim = self._effort_limit
        if np.abs(tau, out=tmp).max() > self._min_effort_limit or self.saturated.any():
            np.greater(tmp, lim, out=self.saturated)
            self.saturation_count += self.saturated
            np.clip(tau, -lim, lim, out=tau)
        g.set_command(tau)
        self._tau = tau
        self._maybe_publish_state(t_s, dt_s, q, qd)

    def _maybe_publish_state(self, t_s, dt_s, q, qd):
        if t_s + 0.5 * dt_s >= self._next_state_t:
            self._next_state_t += self._period
            if self._next_state_t <= t_s:
                self._next_state_t = t_s + self._period
            self._publish_state(t_s, q, qd)

    def _publish_state(self, t_s, q, qd):
        sample = ControllerStateSample(t_s, self.joint_names, self._q_d.copy(), self._qd_d.copy(),
                                       self._qdd_d.copy(), np.array(q), np.array(qd), np.array(self._tau),
                                       self.saturated.copy())
        self.latest_state = sample
        if self._goal is not None:
            self._goal.feedback = sample
        if self._sink is not None:
            self._sink(sample)

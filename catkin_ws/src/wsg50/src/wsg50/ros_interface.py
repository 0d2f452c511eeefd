"""The ROS interface of the wsg50 JointEffortController (imports rospy: loaded only by a ROS node, through
``JointEffortController.ros_interface``).

Under the controller's ``ros_namespace`` (default: its name), as ros_control's gripper_action_controller:

- ``gripper_cmd`` (control_msgs/GripperCommand action, as gripper_action_controller): ``command.position`` = jaw
  gap [m] in [0, max gap] (0 up to the min gap closes fully), ``command.max_effort`` [N] per jaw (0: the configured
  default force; < 0: the effort limit). A goal outside those ranges, not finite, or sent while the controller is
  not running is REJECTED at once (the jaws do not move). An accepted one succeeds when the gap is reached
  (``result.reached_goal``) or the jaws stall on an object (``result.stalled``; ABORTED instead when the
  controller's ``allow_stalling`` is false, as gripper_action_controller's default), aborts on a timeout (sim time:
  the expected duration + ``command_timeout_margin_s``), is preempted by a cancel or a newer command. Feedback and
  result: position (gap), effort (applied per-jaw effort, positive opens), stalled, reached_goal.
- ``command`` (std_msgs/Float64): an effort [N] for both jaws (negative closes), the effort mode.

Under ``wsg_50_namespace`` (default ``/wsg_50_driver``), the services of the WSG50 ROS driver
(wsg_50_common/Move: width [mm], speed [mm/s], 0 = the default speed; error 0 = done, 255 = failed), each blocking
until done as the driver's do: ``move`` (to the width; blocked = failed), ``grasp`` (close on a part of that width
with the configured force; success = stalled on the part, no part = failed), ``release`` (open to the width).
"""
import enum
import math
import threading
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import GripperCommandAction, GripperCommandFeedback, GripperCommandResult
from std_msgs.msg import Float64
from wsg_50_common.srv import Move, MoveResponse

MM_PER_M = 1000.0
ERROR_NONE = 0                 # wsg_50_common/Move error: done
ERROR_FAILED = 255             # ... and anything else (blocked, no part, timeout, bad request)


class Outcome(enum.Enum):
    REACHED = "reached"
    STALLED = "stalled"
    TIMEOUT = "timeout"
    SUPERSEDED = "superseded"      # a newer command (or a controller restart) replaced it
    CANCELLED = "cancelled"


class EffortControllerRos:
    """gripper_cmd, command and the WSG50 driver services for a wsg50 JointEffortController."""

    def __init__(self, controller, context, poll_period_s=0.005, feedback_period_s=0.05):
        self._c = controller
        self._context = context
        self._poll_s = poll_period_s               # wall time between status reads while waiting
        self._feedback_s = feedback_period_s
        cfg = controller.config
        ns = cfg.ros_namespace or controller.name
        self._sub = rospy.Subscriber(f"{ns}/command", Float64, self._effort, queue_size=10, tcp_nodelay=True)
        # an ActionServer (not the simple one): an invalid goal is REJECTED at once, and each accepted one is
        # watched in a thread of its own until it ends
        self._lock = threading.Lock()
        self._active = None          # [goal handle, cancel requested] of the latest accepted goal
        self._server = actionlib.ActionServer(f"{ns}/gripper_cmd", GripperCommandAction, goal_cb=self._on_goal,
                                              cancel_cb=self._on_cancel, auto_start=False)
        self._server.start()
        driver = cfg.wsg_50_namespace.rstrip("/")
        self._services = [rospy.Service(f"{driver}/{name}", Move, callback) for name, callback in
                          (("move", self._move), ("grasp", self._grasp), ("release", self._release))]

    def shutdown(self):
        """Take the ROS names down (the controller is being unloaded); a running goal ends PREEMPTED."""
        with self._lock:
            if self._active is not None:
                self._active[1] = True
        self._server.stop()
        self._sub.unregister()
        for service in self._services:
            service.shutdown()

    # --- effort mode ------------------------------------------------------------------------------------------
    def _effort(self, msg):
        try:
            self._c.command(msg.data)
        except ValueError as e:
            rospy.logwarn_throttle(1.0, f"{self._c.name}/command: {e}")

    # --- waiting for a width command (sim-time deadline) ------------------------------------------------------
    def _run(self, send, target_m, speed_mps, force_n, should_stop=lambda: False, on_status=None):
        """Send a width command (``send(target, speed, force)`` returns its id) and wait for its outcome.
        Returns ``(Outcome, GripperStatus)``; raises ValueError for a bad command."""
        c = self._c
        gap_now = c.status().gap_m
        target, speed, force = c.width_command(target_m, speed_mps, force_n)
        if math.isnan(gap_now):
            gap_now = c.min_gap_m if target > 0.5 * (c.min_gap_m + c.max_gap_m) else c.max_gap_m   # farthest
        timeout_s = c.expected_duration_s(gap_now, target, speed, force) + c.config.command_timeout_margin_s
        command_id = send(target, speed, force)
        deadline_s = self._context.now_s() + timeout_s
        next_feedback = 0.0
        while True:
            s = c.status()
            if s.command_id > command_id:
                return Outcome.SUPERSEDED, s
            if s.command_id == command_id:
                if s.reached:
                    return Outcome.REACHED, s
                if s.stalled:
                    return Outcome.STALLED, s
            if self._context.now_s() > deadline_s:
                return Outcome.TIMEOUT, s
            if should_stop() or rospy.is_shutdown():
                return Outcome.CANCELLED, s
            if on_status is not None and s.command_id == command_id and time.monotonic() >= next_feedback:
                next_feedback = time.monotonic() + self._feedback_s
                on_status(s)
            time.sleep(self._poll_s)

    # --- control_msgs/GripperCommand --------------------------------------------------------------------------
    @staticmethod
    def _fill(msg, s, command_is_current=True):
        msg.position, msg.effort = s.gap_m, s.effort_n
        msg.stalled, msg.reached_goal = bool(s.stalled and command_is_current), bool(s.reached and command_is_current)
        return msg

    def _checked(self, goal):
        """``(position [m], max force [N])`` of a GripperCommand goal; raises ValueError saying what is wrong."""
        c = self._c
        if not c.running:
            raise ValueError(f"{c.name} is {c.state.value}, not running")
        position, force = goal.command.position, goal.command.max_effort
        if not (math.isfinite(position) and 0.0 <= position <= c.max_gap_m + 1e-9):
            raise ValueError(f"{c.name}: command.position {position!r} m is outside the stroke [0, "
                             f"{c.max_gap_m:.4f}] m (0 .. {c.min_gap_m:.4f} m closes fully)")
        force = c.effort_limit_n if force < 0 else force
        # GripperCommand has no speed: as ros_control's gripper_action_controller, move as fast as the drive
        # allows (the WSG50's max speed), the effort bounded by max_effort
        c.width_command(position, c.config.width.max_speed_mps, force)      # raises ValueError naming the value
        return position, force

    def _on_goal(self, handle):
        try:
            position, force = self._checked(handle.get_goal())
        except ValueError as e:
            result = self._fill(GripperCommandResult(), self._c.status(), False)
            handle.set_rejected(result, f"outside the limits or not running: {e}")
            return
        active = [handle, False]
        with self._lock:
            previous, self._active = self._active, active
            handle.set_accepted()
        if previous is not None:
            previous[1] = True        # its watcher sees the newer command (superseded) or this flag
        threading.Thread(target=self._execute, args=(active, position, force), daemon=True,
                         name=f"{self._c.name}_goal").start()

    def _on_cancel(self, handle):
        with self._lock:
            active = self._active
        if active is not None and active[0].get_goal_id().id == handle.get_goal_id().id:
            active[1] = True

    def _execute(self, active, position, force):
        c = self._c
        handle = active[0]
        result = GripperCommandResult()
        try:
            outcome, s = self._run(c.command_width, position, c.config.width.max_speed_mps, force,
                                   should_stop=lambda: active[1],
                                   on_status=lambda s: handle.publish_feedback(
                                       self._fill(GripperCommandFeedback(), s)))
        except ValueError as e:          # the controller changed between the check and the command
            self._fill(result, c.status(), False)
            handle.set_aborted(result, str(e))
            return
        finally:
            with self._lock:
                if self._active is active:
                    self._active = None
        self._fill(result, s, outcome in (Outcome.REACHED, Outcome.STALLED))
        if outcome is Outcome.REACHED or (outcome is Outcome.STALLED and c.config.allow_stalling):
            handle.set_succeeded(result, outcome.value)
        elif outcome is Outcome.STALLED:
            handle.set_aborted(result, f"{c.name}: stalled at a gap of {s.gap_m:.4f} m (allow_stalling is false)")
        elif outcome is Outcome.TIMEOUT:
            handle.set_aborted(result, f"{c.name}: gap {s.gap_m:.4f} m did not reach "
                                       f"{position:.4f} m and did not stall in time")
        else:
            if outcome is Outcome.CANCELLED and handle.get_goal_status().status == GoalStatus.PREEMPTING:
                c.command_width(s.gap_m, 0.0, force)     # a cancel: hold where the jaws are
            handle.set_canceled(result, outcome.value)

    # --- the WSG50 driver's services --------------------------------------------------------------------------
    def _service(self, what, send, width_mm, speed_mm_s, success):
        c = self._c
        width_m, speed_mps = width_mm / MM_PER_M, speed_mm_s / MM_PER_M
        if not (math.isfinite(width_m) and 0.0 <= width_m <= c.max_gap_m + 1e-9):
            rospy.logerr(f"{c.name}: {what}: width {width_mm} mm is outside [0, {c.max_gap_m * MM_PER_M:.0f}] mm")
            return MoveResponse(error=ERROR_FAILED)
        try:
            outcome, s = self._run(send, width_m, speed_mps, 0.0)
        except ValueError as e:
            rospy.logerr(f"{c.name}: {what}: {e}")
            return MoveResponse(error=ERROR_FAILED)
        if outcome is success:
            return MoveResponse(error=ERROR_NONE)
        rospy.logwarn(f"{c.name}: {what} to {width_mm:.1f} mm: {outcome.value} at a gap of "
                      f"{s.gap_m * MM_PER_M:.1f} mm")
        return MoveResponse(error=ERROR_FAILED)

    def _move(self, req):
        return self._service("move", self._c.command_width, req.width, req.speed, Outcome.REACHED)

    def _grasp(self, req):
        # grasp_part aims inside the part: the width sent is the part's, as the driver's grasp takes it
        c = self._c
        return self._service("grasp", lambda target, speed, force: c.grasp_part(target, speed),
                             req.width, req.speed, Outcome.STALLED)

    def _release(self, req):
        return self._service("release", self._c.command_width, req.width, req.speed, Outcome.REACHED)

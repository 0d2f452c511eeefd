"""The ROS interface of the UR5 JointPositionController, with ros_control's joint_trajectory_controller names and
control_msgs semantics (imports rospy: loaded only by a ROS node, through ``JointPositionController.ros_interface``).

Under the controller's ``ros_namespace`` (default: its name):

- ``follow_joint_trajectory`` (control_msgs/FollowJointTrajectory action). The goal's joints may come in any order
  (mapped by name); ``path_tolerance``/``goal_tolerance`` per joint: 0 = the controller's default, < 0 = no check
  (position path tolerances; goal position and velocity tolerances); ``goal_time_tolerance`` 0 = the default
  ``goal_time``; ``trajectory.header.stamp`` is the start time (0 = now; a stamp whose trajectory has already ended
  gives OLD_HEADER_TIMESTAMP). An invalid goal is REJECTED (as joint_trajectory_controller) with INVALID_GOAL,
  INVALID_JOINTS or OLD_HEADER_TIMESTAMP, and so is every goal while the controller is stopped; limits:
  docs/CONTRACTS.md "Limits". An accepted one ends SUCCEEDED (SUCCESSFUL), ABORTED (PATH_TOLERANCE_VIOLATED,
  GOAL_TOLERANCE_VIOLATED) or PREEMPTED (a cancel, a newer goal or a ``command``). Feedback: desired, actual, error.
  A goal with the controller's joints and no points stops the arm and succeeds.
- ``state`` (control_msgs/JointTrajectoryControllerState) at the controller's state rate in sim time.
- ``command`` (trajectory_msgs/JointTrajectory), as joint_trajectory_controller's: the trajectory replaces the rest
  of the current one from its start time (``header.stamp``, 0 = now), with no tolerance checks; it preempts a
  running action goal. No points: stop (hold the position). An invalid one is dropped with a warning.
"""
import math
import threading
import time

import actionlib
import numpy as np
import rospy
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryFeedback,
                              FollowJointTrajectoryResult, JointTrajectoryControllerState)
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ros_utils.publishers import synchronous_publisher

from . import trajectory as tj


def _point(q, qd=None, qdd=None, effort=None, t_s=0.0):
    return JointTrajectoryPoint(positions=list(q), velocities=[] if qd is None else list(qd),
                                accelerations=[] if qdd is None else list(qdd),
                                effort=[] if effort is None else list(effort), time_from_start=rospy.Duration(t_s))


def ros_namespace(controller):
    """The namespace of a controller's ROS names: its ``ros_namespace`` config, or its name."""
    return controller.config.ros_namespace or controller.name


def tolerances(joint_names, tolerance_msgs, field, default):
    """Per-joint tolerances in the controller's order ``joint_names`` from control_msgs/JointTolerance messages:
    0 keeps ``default``, < 0 disables the check (0 in the result). Raises TrajectoryError(INVALID_JOINTS) for a
    joint the controller does not have, TrajectoryError(INVALID_GOAL) for a tolerance that is not finite."""
    out = np.array(default, dtype=float)
    for tol in tolerance_msgs:
        if tol.name not in joint_names:
            raise tj.TrajectoryError(tj.INVALID_JOINTS, f"{field} tolerance for unknown joint '{tol.name}' "
                                                        f"(the controller has {list(joint_names)})")
        v = float(getattr(tol, field))
        if not math.isfinite(v):
            raise tj.TrajectoryError(tj.INVALID_GOAL, f"{field} tolerance of '{tol.name}' must be finite, got {v}")
        i = joint_names.index(tol.name)
        out[i] = out[i] if v == 0 else (v if v > 0 else 0.0)
    return out


class TrajectoryControllerRos:
    """ROS interface of a JointPositionController (see the module docstring for its names and semantics)."""

    def __init__(self, controller, context, feedback_period_s=0.05):
        self._c = controller
        self._context = context
        self._feedback_period_s = feedback_period_s    # wall time between feedback messages of a running goal
        ns = ros_namespace(controller)
        # synchronous: published from the physics loop (see ros_utils.publishers)
        self._state_pub = synchronous_publisher(f"{ns}/state", JointTrajectoryControllerState)
        controller.set_state_sink(self._publish_state)
        self._sub = rospy.Subscriber(f"{ns}/command", JointTrajectory, self._command,
                                     queue_size=1, tcp_nodelay=True)
        # an ActionServer (not the simple one): an invalid goal is REJECTED at once, as ros_control's
        # joint_trajectory_controller does, and an accepted one runs in a watcher thread of its own
        self._lock = threading.Lock()
        self._current = None            # (goal handle, TrajectoryGoal) of the latest accepted goal
        self._server = actionlib.ActionServer(f"{ns}/follow_joint_trajectory", FollowJointTrajectoryAction,
                                              goal_cb=self._on_goal, cancel_cb=self._on_cancel, auto_start=False)
        self._server.start()

    def shutdown(self):
        """Take the ROS names down (the controller is being unloaded); a running goal ends PREEMPTED."""
        self._preempt_current("controller unloaded")
        self._c.set_state_sink(None)
        self._server.stop()
        self._sub.unregister()
        self._state_pub.unregister()

    @staticmethod
    def _fill(msg, s):
        msg.header.stamp = rospy.Time.from_sec(s.t_s)
        msg.joint_names = list(s.joint_names)
        msg.desired = _point(s.desired_position, s.desired_velocity, s.desired_acceleration)
        msg.actual = _point(s.actual_position, s.actual_velocity, effort=s.effort)
        msg.error = _point(s.desired_position - s.actual_position, s.desired_velocity - s.actual_velocity)
        return msg

    def _publish_state(self, sample):
        if self._state_pub.get_num_connections() > 0:
            self._state_pub.publish(self._fill(JointTrajectoryControllerState(), sample))

    def _preempt_current(self, why):
        with self._lock:
            current, self._current = self._current, None
        if current is not None:
            current[1].finish(tj.PREEMPTED, why)

    def _command(self, msg):
        """``command``: a trajectory with replace semantics and no tolerances; no points: stop."""
        c = self._c
        try:
            if not c.running:
                raise ValueError(f"the controller is {c.state.value}")
            if not msg.points:
                self._preempt_current("stopped by an empty trajectory on command")
                c.command_stop()
                return
            trajectory, stamp = self._trajectory(msg)
            n = len(c.joint_names)
            goal = c.make_goal(trajectory, np.zeros(n), np.zeros(n), np.zeros(n), 0.0,
                               start_time_s=stamp if stamp > 0.0 else None)
        except ValueError as e:          # TrajectoryError too
            rospy.logwarn_throttle(1.0, f"{c.name}/command: dropped: {e}")
            return
        self._preempt_current("preempted by a trajectory on command")
        c.command_trajectory(goal)

    def _trajectory(self, traj):
        """The controller's JointTrajectory for a trajectory_msgs/JointTrajectory with points, and its start time
        [s] (0: now); raises TrajectoryError with its code."""
        c = self._c
        pts = traj.points
        if len(pts) > tj.MAX_POINTS:      # before converting them
            raise tj.TrajectoryError(tj.INVALID_GOAL, f"the trajectory has {len(pts)} points, more than the limit "
                                                      f"of {tj.MAX_POINTS}")
        trajectory = c.validate_trajectory(traj.joint_names, [p.time_from_start.to_sec() for p in pts],
                                           [p.positions for p in pts], [p.velocities for p in pts],
                                           [p.accelerations for p in pts])
        stamp = traj.header.stamp.to_sec()
        now = self._context.now_s()
        if stamp > now + tj.MAX_DURATION_S:
            raise tj.TrajectoryError(tj.INVALID_GOAL, f"the trajectory starts at {stamp:.3f} s, more than "
                                                      f"{tj.MAX_DURATION_S:g} s after now ({now:.3f} s)")
        if stamp > 0.0 and stamp + trajectory.duration_s < now:
            raise tj.TrajectoryError(tj.OLD_HEADER_TIMESTAMP, f"the trajectory (start {stamp:.3f} s, duration "
                                                              f"{trajectory.duration_s:.3f} s) ended before now "
                                                              f"({now:.3f} s)")
        return trajectory, stamp

    def _goal(self, goal_msg):
        """The controller's TrajectoryGoal for a control_msgs goal, None for a stop (the controller's joints and no
        points); raises TrajectoryError with its code."""
        c = self._c
        traj = goal_msg.trajectory
        if not c.running:
            raise tj.TrajectoryError(tj.INVALID_GOAL, f"{c.name} is {c.state.value}, not running")
        if not traj.points:
            if sorted(traj.joint_names) != sorted(c.joint_names):
                raise tj.TrajectoryError(tj.INVALID_JOINTS, f"joint names {list(traj.joint_names)} do not match "
                                                            f"the controller's {list(c.joint_names)}")
            return None
        trajectory, stamp = self._trajectory(traj)
        names = c.joint_names
        ignored = [t.name for t in goal_msg.path_tolerance if t.velocity != 0 or t.acceleration != 0]
        ignored += [t.name for t in goal_msg.goal_tolerance if t.acceleration != 0]
        if ignored:
            rospy.logwarn(f"{c.name}: path velocity/acceleration and goal acceleration tolerances are not checked "
                          f"(joints {sorted(set(ignored))})")
        goal_time_s = goal_msg.goal_time_tolerance.to_sec()
        if not 0.0 <= goal_time_s <= tj.MAX_DURATION_S:
            raise tj.TrajectoryError(tj.INVALID_GOAL, f"goal_time_tolerance must be in [0, {tj.MAX_DURATION_S:g}] s, "
                                                      f"got {goal_time_s} s")
        return c.make_goal(
            trajectory,
            tolerances(names, goal_msg.path_tolerance, "position", c.path_tolerance),
            tolerances(names, goal_msg.goal_tolerance, "position", c.goal_tolerance),
            tolerances(names, goal_msg.goal_tolerance, "velocity",
                       np.full(len(names), c.config.stopped_velocity_tolerance)),
            goal_time_s or c.config.goal_time,
            start_time_s=stamp if stamp > 0.0 else None)

    def _on_goal(self, handle):
        """A new goal (the action server's goal thread): rejected with its code, or accepted, sent to the
        controller (which preempts the running goal) and watched until it ends."""
        result = FollowJointTrajectoryResult()
        try:
            goal = self._goal(handle.get_goal())
        except (tj.TrajectoryError, ValueError) as e:
            result.error_code = getattr(e, "code", tj.INVALID_GOAL)
            result.error_string = str(e)
            handle.set_rejected(result, str(e))
            return
        if goal is None:               # no points: stop, as joint_trajectory_controller (accepted, then done)
            self._preempt_current("stopped by an empty trajectory")
            handle.set_accepted()
            self._c.command_stop()
            result.error_code = tj.SUCCESSFUL
            handle.set_succeeded(result, "stopped")
            return
        with self._lock:
            previous, self._current = self._current, (handle, goal)
            handle.set_accepted()
            self._c.command_trajectory(goal)
        if previous is not None:     # if the controller never took it (replaced within one cycle), end it here
            previous[1].finish(tj.PREEMPTED, "preempted by a new trajectory")
        threading.Thread(target=self._watch, args=(handle, goal), daemon=True,
                         name=f"{self._c.name}_goal").start()

    def _on_cancel(self, handle):
        with self._lock:
            current = self._current
        if current is not None and current[0].get_goal_id().id == handle.get_goal_id().id:
            current[1].cancel()          # the controller stops where the desired state is and ends the goal

    def _watch(self, handle, goal):
        cancel_deadline = None
        while not goal.done.wait(self._feedback_period_s):
            if rospy.is_shutdown():         # the physics loop stops too: nobody will finish the goal
                goal.cancel()
                return
            status = handle.get_goal_status().status
            if status == GoalStatus.PREEMPTING:
                cancel_deadline = cancel_deadline or time.monotonic() + 2.0
                if time.monotonic() > cancel_deadline:       # the controller is gone (stopped): end it here
                    goal.finish(tj.PREEMPTED, "cancelled")
            elif goal.feedback is not None:
                handle.publish_feedback(self._fill(FollowJointTrajectoryFeedback(), goal.feedback))
        with self._lock:
            if self._current is not None and self._current[1] is goal:
                self._current = None
        result = FollowJointTrajectoryResult()
        result.error_code = goal.error_code if goal.error_code not in (None, tj.PREEMPTED) else tj.SUCCESSFUL
        result.error_string = goal.error_string
        if goal.error_code == tj.SUCCESSFUL:
            handle.set_succeeded(result)
        elif goal.error_code in (None, tj.PREEMPTED):
            handle.set_canceled(result, goal.error_string or "preempted")     # ACTIVE/PREEMPTING -> PREEMPTED
        else:
            handle.set_aborted(result, goal.error_string)

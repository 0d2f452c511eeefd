"""The ROS interface of the UR5 JointPositionController (imports rospy: loaded only by a ROS node, through
``JointPositionController.ros_interface``)."""
import actionlib
import numpy as np
import rospy
from trajectory_msgs.msg import JointTrajectoryPoint

import rovi_msgs.msg as rm

from . import trajectory as tj


def _point(q, qd=None, qdd=None, effort=None, t_s=0.0):
    return JointTrajectoryPoint(positions=list(q), velocities=[] if qd is None else list(qd),
                                accelerations=[] if qdd is None else list(qdd),
                                effort=[] if effort is None else list(effort), time_from_start=rospy.Duration(t_s))


class TrajectoryControllerRos:
    """ROS interface of a JointPositionController.

    - ``<name>/command`` (trajectory_msgs/JointTrajectoryPoint): a set-point, positions in the controller's order;
    - ``<name>/follow_joint_trajectory`` (rovi_msgs/FollowJointTrajectory action);
    - ``<name>/state`` (rovi_msgs/FollowJointTrajectoryFeedback) at the controller's state rate.
    """

    def __init__(self, controller, context, feedback_period_s=0.05):
        self._c = controller
        self._context = context
        self._feedback_period_s = feedback_period_s
        self._state_pub = rospy.Publisher(f"{controller.name}/state", rm.FollowJointTrajectoryFeedback, queue_size=1)
        controller.set_state_sink(self._publish_state)
        self._sub = rospy.Subscriber(f"{controller.name}/command", JointTrajectoryPoint, self._setpoint,
                                     queue_size=1, tcp_nodelay=True)
        self._server = actionlib.SimpleActionServer(f"{controller.name}/follow_joint_trajectory",
                                                    rm.FollowJointTrajectoryAction, execute_cb=self._execute,
                                                    auto_start=False)
        self._server.start()

    def _feedback(self, s):
        fb = rm.FollowJointTrajectoryFeedback(joint_names=list(s.joint_names))
        fb.header.stamp = rospy.Time.from_sec(s.t_s)
        fb.desired = _point(s.desired_position, s.desired_velocity, s.desired_acceleration)
        fb.actual = _point(s.actual_position, s.actual_velocity, effort=s.effort)
        fb.error = _point(s.desired_position - s.actual_position, s.desired_velocity - s.actual_velocity)
        return fb

    def _publish_state(self, sample):
        if self._state_pub.get_num_connections() > 0:
            self._state_pub.publish(self._feedback(sample))

    def _setpoint(self, msg):
        try:
            self._c.command_setpoint(msg.positions, msg.velocities, msg.accelerations)
        except ValueError as e:
            rospy.logwarn_throttle(1.0, str(e))

    def _tolerances(self, tolerances, field, default):
        out = np.array(default, dtype=float)
        for tol in tolerances:
            if tol.name not in self._c.joint_names:
                raise ValueError(f"tolerance for unknown joint '{tol.name}'")
            v = getattr(tol, field)
            i = self._c.joint_names.index(tol.name)
            out[i] = out[i] if v == 0 else (v if v > 0 else 0.0)   # 0: default; < 0: no check
        return out

    def _execute(self, goal_msg):
        c, result = self._c, rm.FollowJointTrajectoryResult()
        traj = goal_msg.trajectory
        try:
            pts = traj.points
            trajectory = c.validate_trajectory(traj.joint_names, [p.time_from_start.to_sec() for p in pts],
                                               [p.positions for p in pts], [p.velocities for p in pts],
                                               [p.accelerations for p in pts])
            stamp = traj.header.stamp.to_sec()
            now = self._context.now_s()
            if stamp > 0.0 and stamp + trajectory.duration_s < now:
                raise tj.TrajectoryError(tj.OLD_HEADER_TIMESTAMP, f"the trajectory ended before now ({now:.3f} s)")
            default_goal_t = c.config.goal_time
            goal = c.make_goal(
                trajectory,
                self._tolerances(goal_msg.path_tolerance, "position", c.path_tolerance),
                self._tolerances(goal_msg.goal_tolerance, "position", c.goal_tolerance),
                self._tolerances(goal_msg.goal_tolerance, "velocity",
                                 np.full(len(c.joint_names), c.config.stopped_velocity_tolerance)),
                goal_msg.goal_time_tolerance.to_sec() or default_goal_t,
                start_time_s=stamp if stamp > 0.0 else None)
        except (tj.TrajectoryError, ValueError) as e:
            result.error_code = getattr(e, "code", tj.INVALID_GOAL)
            result.error_string = str(e)
            self._server.set_aborted(result, str(e))
            return
        c.command_trajectory(goal)
        while not goal.done.wait(self._feedback_period_s):
            if self._server.is_preempt_requested() or rospy.is_shutdown():
                goal.cancel()
                goal.done.wait(2.0)
                break
            if goal.feedback is not None:
                self._server.publish_feedback(self._feedback(goal.feedback))
        result.error_code = goal.error_code if goal.error_code not in (None, tj.PREEMPTED) else tj.SUCCESSFUL
        result.error_string = goal.error_string
        if goal.error_code == tj.SUCCESSFUL:
            self._server.set_succeeded(result)
        elif goal.error_code in (None, tj.PREEMPTED):
            self._server.set_preempted(result, goal.error_string or "preempted")
        else:
            self._server.set_aborted(result, goal.error_string)

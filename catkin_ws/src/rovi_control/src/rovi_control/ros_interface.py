"""The ROS interface of rovi_control's JointStateController (imports rospy: loaded only by a ROS node, through
``JointStateController.ros_interface``)."""
import rospy
from sensor_msgs.msg import JointState

from ros_utils.publishers import synchronous_publisher


class JointStatePublisher:
    """The sink of a JointStateController: publishes sensor_msgs/JointState on ``topic``, sim-time stamped."""

    def __init__(self, controller, context=None, topic="joint_states"):
        # synchronous: from the physics loop, a queued publisher yields the GIL once per subscriber per message
        # (ros_utils.publishers); and no message is dropped at this end
        self._pub = synchronous_publisher(topic, JointState)
        self._c = controller
        controller.set_sink(self)

    def shutdown(self):
        """Stop publishing (the controller is being unloaded)."""
        self._c.set_sink(None)
        self._pub.unregister()

    def __call__(self, t_s, names, position, velocity, effort):
        if self._pub.get_num_connections() == 0:
            return
        msg = JointState(name=names, position=position.tolist(), velocity=velocity.tolist(), effort=effort.tolist())
        msg.header.stamp = rospy.Time.from_sec(t_s)
        self._pub.publish(msg)

"""The ROS interface of rovi_control's JointStateController (imports rospy: loaded only by a ROS node, through
``JointStateController.ros_interface``)."""
import rospy
from sensor_msgs.msg import JointState

# One second of /joint_states at 100 Hz: a subscriber on a loaded machine (real_time_factor 0) may fall behind by
# that much without rospy dropping a message.
QUEUE_SIZE = 100


class JointStatePublisher:
    """The sink of a JointStateController: publishes sensor_msgs/JointState on ``topic``, sim-time stamped."""

    def __init__(self, controller, context=None, topic="joint_states"):
        self._pub = rospy.Publisher(topic, JointState, queue_size=QUEUE_SIZE)
        controller.set_sink(self)

    def __call__(self, t_s, names, position, velocity, effort):
        if self._pub.get_num_connections() == 0:
            return
        msg = JointState(name=names, position=position.tolist(), velocity=velocity.tolist(), effort=effort.tolist())
        msg.header.stamp = rospy.Time.from_sec(t_s)
        self._pub.publish(msg)

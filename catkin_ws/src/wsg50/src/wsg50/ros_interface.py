"""The ROS interface of the wsg50 JointEffortController (imports rospy: loaded only by a ROS node, through
``JointEffortController.ros_interface``)."""
import rospy
from std_msgs.msg import Float64


class EffortControllerRos:
    """``<name>/command`` (std_msgs/Float64, N) for a wsg50 JointEffortController."""

    def __init__(self, controller, context=None):
        self._c = controller
        self._sub = rospy.Subscriber(f"{controller.name}/command", Float64, self._cb, queue_size=10,
                                     tcp_nodelay=True)

    def _cb(self, msg):
        try:
            self._c.command(msg.data)
        except ValueError as e:
            rospy.logwarn_throttle(1.0, str(e))

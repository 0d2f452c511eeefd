"""A tf2 listener of /tf_static alone (imports rospy: nodes only).

A workcell's sensors and robot base are fixed frames, published once on the latched /tf_static. A full
tf2_ros.TransformListener also deserialises every /tf message, which robot_state_publisher sends with every joint
state: at a high real-time factor thousands a second, for frames these clients never look up.
"""
import rospy
from tf2_msgs.msg import TFMessage


class StaticTransformListener:
    """Feeds ``buffer`` (a tf2_ros.Buffer) with the static transforms on /tf_static."""

    def __init__(self, buffer, topic: str = "/tf_static", authority: str = "static_tf_listener"):
        self._buffer, self._authority = buffer, authority
        self._sub = rospy.Subscriber(topic, TFMessage, self._on_msg, queue_size=100)

    def _on_msg(self, msg):
        for transform in msg.transforms:
            self._buffer.set_transform_static(transform, self._authority)

    def unregister(self):
        self._sub.unregister()


def transform_listener(buffer, static_only: bool):
    """A listener of /tf_static alone (``static_only``) or tf2_ros's full one."""
    if static_only:
        return StaticTransformListener(buffer)
    import tf2_ros
    return tf2_ros.TransformListener(buffer)

"""Publishers for a simulator's physics thread (imports rospy: nodes only).

rospy's queued publisher (any ``queue_size``) ends every publish with ``time.sleep(0)`` once per subscriber
connection, to hand the message to that connection's writer thread. In a physics loop that publishes /clock to
every node of the graph, each of those yields gives the GIL to whichever thread wants it for up to a switch interval
(5 ms): measured in bullet_sim_node at real_time_factor 0, a third of the physics thread's time went to publishing.
A synchronous publisher (``queue_size=None``) writes the serialised message to each socket in the caller's thread,
with no yield; for small messages on local sockets (the clock, joint states) the write does not block.
"""
import warnings

import rospy


def synchronous_publisher(topic: str, msg_class, **kwargs) -> rospy.Publisher:
    """``rospy.Publisher(topic, msg_class, queue_size=None, **kwargs)`` without rospy's warning about it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SyntaxWarning)
        return rospy.Publisher(topic, msg_class, queue_size=None, **kwargs)

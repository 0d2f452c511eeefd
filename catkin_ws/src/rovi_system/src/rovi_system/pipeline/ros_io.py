"""Small rospy helpers of the ROS workcell backend (imports rospy: used by ros_workcell and the nodes only).

Waits are on sim time (the workcell's clock) with a wall-clock guard, so that a stopped simulator gives a clear
error instead of a hang, and a loaded machine (slow sim) only makes them take longer.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, Optional

import rospy


class RosWorkcellError(RuntimeError):
    """A workcell interface (topic, action, service) did not answer; the message names it."""


class LatestMessage:
    """The latest message of a topic; ``wait_newer(stamp)`` waits for one stamped at or after ``stamp``.

    ``lazy``: subscribe only while a caller waits, as a camera driver's lazy publisher expects (the simulator
    renders a sensor only while someone subscribes). ``raw``: keep the serialised bytes (rospy.AnyMsg) and decode
    only the message that ``latest`` returns: a simulator far faster than real time sends thousands of joint
    states a second, and decoding each would take this process's CPU (and GIL) from the pipeline.
    """

    # rospy gives all subscribers of a topic in one process one connection with the first one's queue: a deep
    # queue, so that another subscriber here (e.g. tf's, a recorder's) never loses messages because of this one.
    def __init__(self, topic: str, msg_class, lazy: bool = False, buff_size: int = 2 ** 24, queue_size: int = 100,
                 raw: bool = False):
        self.topic, self._class, self._buff_size = topic, msg_class, buff_size
        self._raw = raw
        self._cond = threading.Condition()
        self._msg = None
        self._sub = None
        self._lazy = lazy
        self._queue_size = queue_size
        if not lazy:
            self._subscribe()

    def _subscribe(self):
        if self._sub is None:
            self._sub = rospy.Subscriber(self.topic, rospy.AnyMsg if self._raw else self._class, self._on_msg,
                                         queue_size=self._queue_size,
                                         buff_size=self._buff_size, tcp_nodelay=True)

    def _on_msg(self, msg):
        with self._cond:
            self._msg = msg
            self._cond.notify_all()

    @property
    def latest(self):
        with self._cond:
            msg = self._msg
        return self._decode(msg)

    def _decode(self, msg):
        if self._raw and msg is not None:
            return self._class().deserialize(msg._buff)
        return msg

    def wait_newer(self, stamp: Optional[rospy.Time] = None, timeout_wall_s: float = 30.0):
        """The first message stamped at or after ``stamp`` (None: any message)."""
        self._subscribe()
        end = time.monotonic() + timeout_wall_s
        try:
            with self._cond:
                while self._msg is None or (stamp is not None and self._decode(self._msg).header.stamp < stamp):
                    left = end - time.monotonic()
                    if left <= 0.0:
                        raise RosWorkcellError(f"no message on {self.topic} "
                                               f"{'' if stamp is None else f'newer than {stamp.to_sec():.3f} s '}"
                                               f"within {timeout_wall_s:.0f} s (wall)")
                    if rospy.is_shutdown():
                        raise RosWorkcellError(f"ROS shut down while waiting for {self.topic}")
                    self._cond.wait(min(left, 0.2))
                return self._decode(self._msg)
        finally:
            if self._lazy:
                self.close()

    def close(self):
        if self._sub is not None:
            self._sub.unregister()
            self._sub = None


def wait_sim(duration_s: float, timeout_wall_s: float) -> None:
    """Let ``duration_s`` of sim time pass (the simulator keeps stepping); raises if the clock stalls."""
    end_sim = rospy.get_time() + max(0.0, duration_s)
    wait_until(lambda: rospy.get_time() >= end_sim, timeout_wall_s, f"{duration_s:.2f} s of sim time to pass")


def wait_until(condition: Callable[[], bool], timeout_wall_s: float, what: str, poll_wall_s: float = 0.002) -> None:
    """Poll ``condition`` until it holds; raises RosWorkcellError naming ``what`` after ``timeout_wall_s``."""
    end = time.monotonic() + timeout_wall_s
    while not condition():
        if rospy.is_shutdown():
            raise RosWorkcellError(f"ROS shut down while waiting for {what}")
        if time.monotonic() > end:
            raise RosWorkcellError(f"timed out after {timeout_wall_s:.0f} s (wall) waiting for {what}")
        time.sleep(poll_wall_s)


def service_proxy(name: str, srv_class, timeout_wall_s: float):
    """A persistent-less proxy, after waiting for the service; raises RosWorkcellError naming it."""
    try:
        rospy.wait_for_service(name, timeout=timeout_wall_s)
    except rospy.ROSException as error:
        raise RosWorkcellError(f"service {name} is not available within {timeout_wall_s:.0f} s") from error
    return rospy.ServiceProxy(name, srv_class)

"""A minimal ROS hardware node loop (imports rospy: only nodes use it): a simulated :class:`HardwareInterface`
stepped in sim time with its controllers, publishing /clock, attaching each controller's ROS interface and serving
the controller_manager services (``rovi_control.ros_controller_manager``).

It is what bullet_sim does without the physics engine, for the controllers' rostests against a tiny fake robot
(as ros_controllers' ``test/`` hardware nodes): the hardware only has to implement ``step(dt_s)``.
"""
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock

from .controller_interface import ControllerContext
from .controller_manager import ControllerManager
from .ros_controller_manager import ControllerManagerRos


class FakeHardwareLoop:
    """Steps ``hardware`` (``read`` -> controllers -> ``write`` -> ``step(dt_s)``) and publishes /clock.

    ``controllers``: {name: config with ``type``}; all are loaded, started and given their ROS interfaces.
    ``real_time_factor``: sim seconds per wall second (0: as fast as possible). /clock goes out every
    ``clock_period_s`` of sim time.
    """

    def __init__(self, hardware, controllers, dt_s=0.001, real_time_factor=1.0, clock_period_s=0.004):
        if not dt_s > 0.0 or not real_time_factor >= 0.0 or not clock_period_s > 0.0:
            raise ValueError(f"dt_s {dt_s} and clock_period_s {clock_period_s} must be > 0, real_time_factor "
                             f"{real_time_factor} >= 0")
        self.hardware = hardware
        self.dt_s = float(dt_s)
        self.real_time_factor = float(real_time_factor)
        self.step_count = 0
        self._clock_every = max(1, int(round(clock_period_s / dt_s)))
        self._clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self._step_lock = threading.Lock()       # held for each step: call() runs between two
        self.manager = ControllerManager(hardware)
        self.manager.load_all(controllers)
        self.manager.start(self.manager.names, 0.0)
        context = ControllerContext(now_s=lambda: self.time_s)
        self.controller_manager_ros = ControllerManagerRos(self.manager, self.call, context, controllers)
        self._publish_clock()

    def call(self, fn):
        """Run ``fn()`` between two steps (from any thread) and return its result."""
        with self._step_lock:
            return fn()

    @property
    def time_s(self):
        return self.step_count * self.dt_s

    def _publish_clock(self):
        self._clock.publish(Clock(clock=rospy.Time.from_sec(self.time_s)))

    def run(self, should_stop=rospy.is_shutdown):
        wall0 = time.monotonic()
        while not should_stop():
            t_s = self.time_s
            with self._step_lock:
                self.hardware.read()
                self.manager.update(t_s, self.dt_s)
                self.hardware.write()
                self.hardware.step(self.dt_s)
                self.step_count += 1
            if self.step_count % self._clock_every == 0:
                self._publish_clock()
                if self.real_time_factor > 0.0:
                    ahead_s = self.time_s / self.real_time_factor - (time.monotonic() - wall0)
                    if ahead_s > 0.0:
                        time.sleep(ahead_s)
                else:
                    time.sleep(0)          # let the service and action threads run

"""JointStateController: samples every joint's state at a fixed rate in sim time and hands it to a sink."""
import numpy as np

from .controller_interface import Controller, pop_known
from .hardware import JointGroup


class JointStateController(Controller):
    """Type ``rovi_control/JointStateController``.

    Parameters: ``publish_rate_hz`` (default 100), ``joint_names`` (default: every joint of the hardware).
    Each sample is ``(t_s, names, position, velocity, effort)``; the arrays are copies owned by the sink. The ROS
    node sets the sink with :meth:`set_sink` (it publishes /joint_states); without a sink the latest sample is kept
    in :attr:`latest`.
    """
    ros_interface = "rovi_control.ros_interface:JointStatePublisher"
    claims_joints = False          # it only reads them

    def _init(self, hardware, config):
        cfg = pop_known(config, {"publish_rate_hz": 100.0, "joint_names": None}, self.name)
        rate = float(cfg["publish_rate_hz"])
        if not rate > 0.0:
            return False, f"publish_rate_hz must be > 0, got {rate}"
        names = cfg["joint_names"] or hardware.joint_names
        self._group = JointGroup([hardware.handle(n) for n in names])
        self.period_s = 1.0 / rate
        self._sink = None
        self._next_t = 0.0
        self.latest = None
        return True, ""

    def set_sink(self, sink):
        """``sink(t_s, names, position, velocity, effort)`` is called from the physics thread; keep it cheap."""
        self._sink = sink

    def _starting(self, t_s):
        self._next_t = t_s

    def _update(self, t_s, dt_s):
        # publish when sim time reaches the next sample time (a half-step margin absorbs float rounding)
        if t_s + 0.5 * dt_s < self._next_t:
            return
        self._next_t += self.period_s
        if self._next_t <= t_s:                  # fell behind (e.g. after a time jump): resynchronise
            self._next_t = t_s + self.period_s
        g = self._group
        sample = (t_s, g.names, np.array(g.position), np.array(g.velocity), np.array(g.effort))
        self.latest = sample
        if self._sink is not None:
            self._sink(*sample)

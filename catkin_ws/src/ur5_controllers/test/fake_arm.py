"""A tiny fake arm for the controller's rostest: n independent joints, each an inertia with viscous damping
(q̈ = (τ − d q̇) / I), and the controller's dynamics model ``inverse_dynamics`` for a unit inertia. The plant's
inertia differs from the model's (``inertia`` != 1), so tracking errors are real and the tolerances can be violated.
"""
import numpy as np

from rovi_control import HardwareInterface, JointLimits

DAMPING_N_M_S = 0.5


def inverse_dynamics(q, qd, qdd):
    """The controller's model (``dynamics: fake_arm``): unit inertia, no gravity; the damping is compensated by
    the controller from the hardware handles."""
    return np.array(qdd, dtype=float)


class FakeArm(HardwareInterface):
    """Joints ``names`` within ±π rad, π rad/s, ``effort_n_m``; integrated with semi-implicit Euler in ``step``."""

    def __init__(self, names, inertia=1.3, effort_n_m=50.0, q0=None):
        n = len(names)
        super().__init__(list(names), [JointLimits(-np.pi, np.pi, np.pi, effort_n_m)] * n, [DAMPING_N_M_S] * n)
        self.inertia = float(inertia)
        if q0 is not None:
            self.position[:] = q0

    def read(self):
        pass                      # the state arrays are the plant's state

    def write(self):
        self.effort[:] = self.command

    def step(self, dt_s):
        self.velocity += (self.command - DAMPING_N_M_S * self.velocity) / self.inertia * dt_s
        self.position += self.velocity * dt_s

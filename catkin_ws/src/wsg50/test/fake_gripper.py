"""A tiny fake WSG50 for the gripper controller's tests: two 0.45 kg jaws with the URDF's damping and stroke, and
optionally a stiff part between them (as ros_controllers' test hardware)."""
import numpy as np

from rovi_control import HardwareInterface, JointLimits

import wsg50

JAW_MASS_KG = 0.45                  # slider + finger + pad (wsg50.xacro)
JAW_DAMPING_N_S_PER_M = 0.4


class FakeGripper(HardwareInterface):
    """Both jaws integrated with semi-implicit Euler; a centred part of ``part_width_m`` pushes each pad back with a
    stiff spring-damper. ``pad_force_n`` is the part's last reaction on the right pad (positive opens)."""

    def __init__(self, part_width_m=None, gap_m=0.102):
        names = list(wsg50.FINGER_JOINT_NAMES)
        super().__init__(names, [JointLimits(0.0, wsg50.STROKE_M, 3.14, 150.0)] * 2, [JAW_DAMPING_N_S_PER_M] * 2)
        self.part_width_m = part_width_m
        self.position[:] = 0.5 * (gap_m - wsg50.MIN_GAP_M)
        self.pad_force_n = 0.0

    def read(self):
        pass                        # the state arrays are the plant's state

    def write(self):
        self.effort[:] = self.command

    @property
    def gap_m(self):
        return wsg50.jaw_gap_m(*self.position)

    def step(self, dt_s):
        force = self.command - JAW_DAMPING_N_S_PER_M * self.velocity
        self.pad_force_n = 0.0
        if self.part_width_m is not None:
            # each pad is 0.5 * MIN_GAP_M + q from the centre; the part's face at 0.5 * part width
            depth = 0.5 * (self.part_width_m - wsg50.MIN_GAP_M) - self.position
            reaction = np.where(depth > 0.0, 2.0e4 * depth - 50.0 * self.velocity, 0.0)
            force = force + np.maximum(reaction, 0.0)
            self.pad_force_n = float(max(reaction[0], 0.0))
        self.velocity += force / JAW_MASS_KG * dt_s
        self.position += self.velocity * dt_s
        for i in range(2):
            if not 0.0 <= self.position[i] <= wsg50.STROKE_M:
                self.position[i] = min(max(self.position[i], 0.0), wsg50.STROKE_M)
                self.velocity[i] = 0.0

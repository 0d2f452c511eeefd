"""The width mode of the wsg50 JointEffortController against a tiny fake gripper: two 0.45 kg jaws with the URDF's
damping and stroke, and optionally a stiff part between them. Asserts the ramp, reached, stalled, the force limit."""
import math

import numpy as np
import pytest

from rovi_control import ControllerManager, HardwareInterface, JointLimits

import wsg50

DT_S = 0.001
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


class Rig:
    def __init__(self, hw, config=None):
        self.hw, self.cm = hw, ControllerManager(hw)
        self.c = self.cm.load("gripper", {"type": "wsg50/JointEffortController", **(config or {})})
        self.t_s = 0.0
        self.cm.start(["gripper"], self.t_s)

    def run(self, duration_s, until=None):
        """Step the loop; returns the statuses, stopping early once ``until(status)`` holds."""
        statuses = []
        for _ in range(int(round(duration_s / DT_S))):
            self.cm.update(self.t_s, DT_S)
            self.hw.step(DT_S)
            self.t_s += DT_S
            statuses.append(self.c.status())
            if until is not None and until(statuses[-1]):
                break
        return statuses


def test_move_ramps_at_the_speed_and_reports_reached():
    rig = Rig(FakeGripper(gap_m=0.102))
    command_id = rig.c.command_width(0.052, speed_mps=0.1, max_force_n=20.0)
    statuses = rig.run(1.5, until=lambda s: s.reached)
    last = statuses[-1]
    assert last.command_id == command_id and last.mode == "width" and last.reached and not last.stalled
    assert last.gap_m == pytest.approx(0.052, abs=0.001) and last.target_m == pytest.approx(0.052)
    t_reached = len(statuses) * DT_S
    assert 0.5 <= t_reached <= 0.7                     # 50 mm at 0.1 m/s, plus the PD's lag
    mid = np.array([s.gap_velocity_mps for s in statuses[200:400]])
    assert np.mean(mid) == pytest.approx(-0.1, rel=0.15)    # the gap follows the ramp
    gaps = np.array([s.gap_m for s in rig.run(0.5)])
    assert gaps.min() > 0.052 - 0.002 and abs(gaps[-1] - 0.052) < 0.001    # settles without a large overshoot


def test_the_effort_rate_limit_and_the_force_limit_hold_in_width_mode():
    rig = Rig(FakeGripper(part_width_m=0.060, gap_m=0.102), {"effort_rate_max_n_per_s": 50.0})
    rig.c.command_width(0.002, speed_mps=0.4, max_force_n=4.0)      # into a part: the PD saturates
    efforts = np.array([s.effort_n for s in rig.run(1.0)])
    assert np.max(np.abs(np.diff(efforts))) <= 50.0 * DT_S + 1e-12
    assert np.min(efforts) == pytest.approx(-4.0) and np.max(efforts) <= 4.0 + 1e-12


@pytest.mark.parametrize("force_n", [5.0, 10.0])
def test_closing_on_a_part_stalls_with_the_max_force(force_n):
    hw = FakeGripper(part_width_m=0.060, gap_m=0.102)
    rig = Rig(hw)
    command_id = rig.c.grasp_part(0.065, speed_mps=0.1, force_n=force_n)
    statuses = rig.run(2.0, until=lambda s: s.stalled)
    last = statuses[-1]
    assert last.command_id == command_id and last.stalled and not last.reached
    assert last.gap_m == pytest.approx(0.060 - 2.0 * force_n / 2.0e4, abs=2e-4)    # the part gives a little
    assert last.effort_n == pytest.approx(-force_n)             # the squeeze is the max force ...
    rig.run(0.2)
    assert hw.pad_force_n == pytest.approx(force_n, rel=0.05)   # ... and the part feels it
    assert rig.c.status().stalled                              # it keeps holding


def test_grasp_without_a_part_reaches_instead_of_stalling():
    rig = Rig(FakeGripper(gap_m=0.102))
    rig.c.grasp_part(0.060, speed_mps=0.2)
    last = rig.run(2.0, until=lambda s: s.reached or s.stalled)[-1]
    assert last.reached and not last.stalled
    assert last.target_m <= 0.060 - rig.c.config.width.grasp_overtravel_m      # it aimed inside the part
    assert last.gap_m == pytest.approx(last.target_m, abs=rig.c.config.width.tolerance_m)


def test_opening_to_a_width_and_defaults():
    rig = Rig(FakeGripper(gap_m=0.020))
    rig.c.command_width(0.080)                          # default speed and force
    statuses = rig.run(3.0, until=lambda s: s.reached)
    w = rig.c.config.width
    assert statuses[-1].reached and statuses[-1].gap_m == pytest.approx(0.080, abs=w.tolerance_m)
    assert len(statuses) * DT_S == pytest.approx(0.060 / w.default_speed_mps, abs=0.2)
    assert max(abs(s.effort_n) for s in statuses) <= w.default_force_n + 1e-12


def test_a_new_command_replaces_the_last_one_and_effort_mode_still_works():
    hw = FakeGripper(gap_m=0.102)
    rig = Rig(hw, {"initial_effort_n": 0.0})
    first = rig.c.command_width(0.030, speed_mps=0.1)
    rig.run(0.1)
    second = rig.c.command_width(0.090, speed_mps=0.1)
    assert second > first
    last = rig.run(2.0, until=lambda s: s.reached)[-1]
    assert last.command_id == second and last.target_m == pytest.approx(0.090) and last.reached
    third = rig.c.grasp()                               # effort mode: -10 N, rate limited
    statuses = rig.run(0.5)
    assert statuses[-1].command_id == third and statuses[-1].mode == "effort"
    assert statuses[-1].effort_n == pytest.approx(rig.c.config.grasp_effort_n)
    assert math.isnan(statuses[-1].target_m) and not statuses[-1].reached and not statuses[-1].stalled
    assert statuses[-1].gap_m == pytest.approx(wsg50.MIN_GAP_M, abs=1e-3)   # closed on nothing


def test_the_status_names_a_command_only_once_the_loop_has_taken_it():
    rig = Rig(FakeGripper())
    before = rig.c.status().command_id
    command_id = rig.c.command_width(0.05)
    assert rig.c.status().command_id == before < command_id      # queued, not yet taken
    rig.run(DT_S)
    assert rig.c.status().command_id == command_id
    rig.cm.restart_all(rig.t_s)                                   # a restart supersedes it
    assert rig.c.status().command_id > command_id and rig.c.status().mode == "effort"


@pytest.mark.parametrize("args, what", [((0.5,), "target gap"), ((float("nan"),), "target gap"),
                                        ((0.05, 1.0), "speed"), ((0.05, -0.1), "speed"),
                                        ((0.05, 0.1, 500.0), "max force"), ((0.05, 0.1, -1.0), "max force")])
def test_out_of_range_width_commands_raise_naming_the_value(args, what):
    rig = Rig(FakeGripper())
    with pytest.raises(ValueError, match=what):
        rig.c.command_width(*args)


def test_bad_width_configuration_fails_init():
    from rovi_control import ControllerError
    with pytest.raises(ControllerError, match="kp_n_per_m"):
        Rig(FakeGripper(), {"width": {"kp_n_per_m": 0.0}})
    with pytest.raises(ControllerError, match="unknown key"):
        Rig(FakeGripper(), {"width": {"kp": 1.0}})
    with pytest.raises(ControllerError, match="default_force_n"):
        Rig(FakeGripper(), {"effort_limit_n": 5.0})

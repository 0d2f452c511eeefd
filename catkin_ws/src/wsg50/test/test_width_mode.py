"""The width mode of the wsg50 JointEffortController against a tiny fake gripper: two 0.45 kg jaws with the URDF's
damping and stroke, and optionally a stiff part between them. Asserts the ramp, reached, stalled, the force limit."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from rovi_control import ControllerManager

import wsg50

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fake_gripper import FakeGripper  # noqa: E402

DT_S = 0.001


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


def test_the_drive_rate_limit_and_the_force_limit_hold_in_width_mode():
    rig = Rig(FakeGripper(part_width_m=0.060, gap_m=0.102), {"width": {"effort_rate_max_n_per_s": 500.0}})
    rig.c.command_width(0.002, speed_mps=0.4, max_force_n=4.0)      # into a part: the PD saturates
    efforts = np.array([s.effort_n for s in rig.run(1.0)])
    assert np.max(np.abs(np.diff(efforts))) <= 500.0 * DT_S + 1e-12
    assert np.min(efforts) == pytest.approx(-4.0) and np.max(efforts) <= 4.0 + 1e-12


def test_a_move_that_starts_against_the_open_stop_settles():
    # effort mode's 50 N/s limit behind the PD turned exactly this into a stop-to-stop limit cycle
    rig = Rig(FakeGripper(gap_m=0.102), {"initial_effort_n": 10.0, "effort_rate_max_n_per_s": 50.0})
    rig.run(0.3)
    rig.c.command_width(0.080)
    statuses = rig.run(3.0)
    gaps = np.array([s.gap_m for s in statuses])
    assert statuses[-1].reached and abs(gaps[-1] - 0.080) < 0.001
    assert gaps.min() > 0.080 - 0.002                            # no large overshoot ...
    assert np.ptp(gaps[-1000:]) < 1e-4                           # ... and it stays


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


def test_targets_beyond_the_stroke_are_clamped():
    rig = Rig(FakeGripper(gap_m=0.050))
    rig.c.command_width(0.0)                                   # GripperCommand's "close fully"
    assert rig.run(3.0, until=lambda s: s.reached)[-1].target_m == pytest.approx(wsg50.MIN_GAP_M)
    rig.c.command_width(0.5)
    last = rig.run(3.0, until=lambda s: s.reached)[-1]
    assert last.reached and last.target_m == pytest.approx(wsg50.MIN_GAP_M + 2 * wsg50.STROKE_M)


def test_expected_duration_bounds_an_unobstructed_move():
    rig = Rig(FakeGripper(gap_m=0.100))
    rig.c.command_width(0.020, 0.1, 10.0)
    statuses = rig.run(3.0, until=lambda s: s.reached)
    assert statuses[-1].reached
    assert len(statuses) * DT_S <= rig.c.expected_duration_s(0.100, 0.020, 0.1, 10.0)


@pytest.mark.parametrize("args, what", [((float("nan"),), "target gap"),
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

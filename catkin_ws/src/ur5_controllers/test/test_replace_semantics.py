"""JointPositionController's joint_trajectory_controller semantics without ROS (fake arm, 1 kHz, sim time):
a new trajectory replaces the rest of the running one from its start time, a start time in the past drops the
points before now, and a stop holds the measured position."""
import os
import sys

import numpy as np
import pytest

from rovi_control import ControllerManager

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fake_arm import FakeArm                                         # noqa: E402
from ur5_controllers import trajectory as tj                        # noqa: E402

NAMES = ["a", "b"]
DT_S = 0.001


class Cell:
    def __init__(self, q0=(0.0, 0.0), **config):
        self.hw = FakeArm(NAMES, inertia=1.0, q0=list(q0))
        self.cm = ControllerManager(self.hw)
        self.arm = self.cm.load("arm", dict(type="ur5_controllers/JointPositionController", joint_names=NAMES,
                                            dynamics="fake_arm", **config))
        self.cm.start(["arm"], 0.0)
        self.k = 0
        self.desired = []                # (t_s, desired q)

    @property
    def t_s(self):
        return self.k * DT_S

    def run_until(self, t_end_s):
        while self.t_s < t_end_s - 1e-9:
            self.hw.read()
            self.cm.update(self.t_s, DT_S)
            self.desired.append((self.t_s, self.arm.setpoint))
            self.hw.write()
            self.hw.step(DT_S)
            self.k += 1

    def goal(self, times_s, positions, start_time_s=None):
        traj = self.arm.validate_trajectory(NAMES, times_s, positions)
        return self.arm.make_goal(traj, start_time_s=start_time_s)

    def desired_at(self, t_s):
        return next(q for t, q in self.desired if t >= t_s - 1e-9)


def test_a_later_start_lets_the_running_trajectory_go_on_until_then():
    cell = Cell()
    first = cell.goal([2.0], [[1.0, -1.0]])           # from rest to rest: a cubic, 3 (t/2)² − 2 (t/2)³ (and −)
    cell.arm.command_trajectory(first)
    cell.run_until(0.5)
    second = cell.goal([0.5], [[0.0, 0.0]], start_time_s=1.0)
    cell.arm.command_trajectory(second)
    cell.run_until(1.0)
    # until 1.0 s the first trajectory ran on (the desired state kept moving along it) ...
    s = 0.9 / 2.0
    np.testing.assert_allclose(cell.desired_at(0.9), np.array([1.0, -1.0]) * (3 * s ** 2 - 2 * s ** 3), atol=1e-9)
    cell.run_until(3.0)
    # ... then the second took over from there and reached its point 0.5 s after its start
    np.testing.assert_allclose(cell.desired_at(1.5), [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(cell.hw.position, [0.0, 0.0], atol=2e-3)
    assert second.done.is_set() and second.error_code == tj.SUCCESSFUL


def test_a_newer_waiting_trajectory_replaces_a_waiting_one():
    cell = Cell()
    waiting = cell.goal([0.5], [[0.3, 0.3]], start_time_s=1.0)
    cell.arm.command_trajectory(waiting)
    cell.run_until(0.2)
    newer = cell.goal([0.5], [[-0.3, 0.3]], start_time_s=0.5)
    cell.arm.command_trajectory(newer)
    cell.run_until(2.0)
    assert waiting.error_code == tj.PREEMPTED and newer.error_code == tj.SUCCESSFUL
    np.testing.assert_allclose(cell.hw.position, [-0.3, 0.3], atol=2e-3)


def test_a_start_time_in_the_past_drops_the_points_before_now():
    cell = Cell()
    cell.run_until(1.0)
    # started at 0.2 s: its first point (0.5 s from the start) is past at 1.0 s; the second (1.5 s) is ahead
    goal = cell.goal([0.5, 1.5], [[3.0, 3.0], [0.4, -0.4]], start_time_s=0.2)
    cell.arm.command_trajectory(goal)
    cell.run_until(3.0)
    # the first point never became (nor was approached by) the desired state
    assert max(np.abs(q).max() for _, q in cell.desired) <= 0.4 + 1e-9
    np.testing.assert_allclose(cell.desired_at(1.7), [0.4, -0.4], atol=1e-9)
    assert goal.error_code == tj.SUCCESSFUL


def test_a_trajectory_whose_points_are_all_past_is_old():
    cell = Cell()
    cell.run_until(2.0)
    goal = cell.goal([0.5], [[0.4, 0.4]], start_time_s=1.0)
    cell.arm.command_trajectory(goal)
    cell.run_until(2.1)
    assert goal.error_code == tj.OLD_HEADER_TIMESTAMP
    np.testing.assert_allclose(cell.hw.position, [0.0, 0.0], atol=1e-6)


@pytest.mark.parametrize("stop_s", [0.0, 0.2])
def test_stop_holds_where_the_arm_is(stop_s):
    cell = Cell(stop_trajectory_duration=stop_s)
    running = cell.goal([4.0], [[2.0, -2.0]])
    cell.arm.command_trajectory(running)
    cell.run_until(1.0)
    q_at_stop = cell.hw.position.copy()
    v_at_stop = cell.hw.velocity.copy()
    cell.arm.command_stop()
    cell.run_until(4.0)                  # the slow error pole (−4.1 rad/s) has settled
    assert running.error_code == tj.PREEMPTED
    q_end = cell.hw.position.copy()
    cell.run_until(5.0)
    np.testing.assert_allclose(cell.hw.position, q_end, atol=1e-6)       # at rest
    np.testing.assert_allclose(cell.hw.velocity, 0.0, atol=1e-5)
    # where it stopped: the measured position then, plus q̇ T / 2 with a stop duration T
    np.testing.assert_allclose(q_end, q_at_stop + 0.5 * stop_s * v_at_stop, atol=2e-3)
    assert np.abs(q_end).max() < 1.0                                      # far from the trajectory's end


def test_stopping_the_controller_preempts_a_waiting_trajectory():
    cell = Cell()
    waiting = cell.goal([0.5], [[0.3, 0.3]], start_time_s=5.0)
    cell.arm.command_trajectory(waiting)
    cell.run_until(0.1)
    cell.cm.stop(["arm"], cell.t_s)
    assert waiting.error_code == tj.PREEMPTED

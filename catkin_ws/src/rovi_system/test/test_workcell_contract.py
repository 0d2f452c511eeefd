"""The Workcell contract (workcell_contract.py) on the in-process backend, SimWorkcell; and on FakeWorkcell the
checks a kinematic, sensorless fake can honestly pass (robot, time, trajectory validation, gripper). The ROS
backend runs the same checks in the rostest workcell_contract.test."""
import sys
import unittest
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))   # pytest's importlib mode does not add test/
import workcell_contract as contract  # noqa: E402  pylint: disable=wrong-import-position


class TestSimWorkcellContract(contract.WorkcellContractTests, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        from rovi_system.pipeline.sim_workcell import SimWorkcell
        cls.workcell = SimWorkcell()

    @classmethod
    def tearDownClass(cls):
        cls.workcell.close()

    def world_models(self):
        return set(self.workcell.sim.model_names())


FAKE_CHECKS = [contract.check_world_T_base, contract.check_sim_time, contract.check_execute,
               contract.check_invalid_trajectories, contract.check_gripper]


@pytest.mark.parametrize("check", FAKE_CHECKS, ids=lambda c: c.__name__)
def test_fake_workcell_contract(check):
    from rovi_system.pipeline.fake_workcell import FakeWorkcell
    check(FakeWorkcell())


def test_contract_catches_a_workcell_that_does_not_move():
    """The execute check fails on a backend whose arm ignores the trajectory (the contract can fail)."""
    from rovi_system.pipeline.fake_workcell import FakeWorkcell

    class Stuck(FakeWorkcell):
        def execute(self, trajectory, watch_models=(), goal_tolerance_rad=None):
            result = super().execute(trajectory, watch_models, goal_tolerance_rad)
            self.q_rad = contract.home_q_rad()
            return result

    with pytest.raises(AssertionError, match="from the goal"):
        contract.check_execute(Stuck())


def test_contract_catches_a_wait_that_lets_no_time_pass():
    from rovi_system.pipeline.fake_workcell import FakeWorkcell

    class Frozen(FakeWorkcell):
        def wait(self, duration_s):
            pass

    with pytest.raises(AssertionError, match="sim time pass"):
        contract.check_sim_time(Frozen())

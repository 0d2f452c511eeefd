"""wsg50 JointEffortController against a fake two-joint hardware: rate limit with the real dt, symmetry, limits."""
import numpy as np
import pytest

from rovi_control import ControllerError, ControllerManager, ControllerState, HardwareInterface, JointLimits


class FakeHardware(HardwareInterface):
    """The two jaw joints, whose state the test sets."""

    def __init__(self, names=("joint_r", "joint_l"), effort_limit=150.0):
        super().__init__(list(names), [JointLimits(0.0, 0.05, 3.14, effort_limit)] * len(names), [0.4] * len(names))


def make(config=None, hw=None):
    hw = hw or FakeHardware()
    cm = ControllerManager(hw)
    c = cm.load("gripper", {"type": "wsg50/JointEffortController", **(config or {})})
    cm.start(["gripper"], 0.0)
    return hw, cm, c


@pytest.mark.parametrize("dt_s", [0.001, 0.004])
def test_effort_ramps_at_50_n_per_s_with_the_real_period(dt_s):
    hw, cm, c = make()
    c.grasp()
    efforts = []
    for k in range(int(round(0.3 / dt_s))):
        cm.update(k * dt_s, dt_s)
        efforts.append(hw.command[0])
    efforts = np.array(efforts)
    assert np.max(np.abs(np.diff(efforts))) == pytest.approx(50.0 * dt_s)
    assert efforts[int(round(0.1 / dt_s)) - 1] == pytest.approx(-5.0)      # 0.1 s at 50 N/s
    assert efforts[-1] == pytest.approx(-10.0)                              # reached after 0.2 s
    c.release()
    for k in range(int(round(0.2 / dt_s))):
        cm.update(k * dt_s, dt_s)
    assert hw.command[0] == pytest.approx(0.0, abs=1e-9)                  # halfway through the 0.4 s swing


def test_both_jaws_get_the_same_effort_plus_a_centring_coupling():
    hw, cm, c = make({"initial_effort_n": -10.0, "symmetry_stiffness_n_per_m": 1000.0,
                      "symmetry_damping_n_s_per_m": 0.0})
    cm.update(0.0, 0.001)
    np.testing.assert_allclose(hw.command, [-10.0, -10.0])
    hw.position[:] = [0.030, 0.020]            # right jaw 10 mm further open
    cm.update(0.001, 0.001)
    np.testing.assert_allclose(hw.command, [-20.0, 0.0], atol=1e-9)   # the coupling pushes them back to the centre
    assert hw.command.sum() == pytest.approx(-20.0)           # and adds no net squeeze


def test_commands_are_clamped_and_validated():
    hw, cm, c = make({"effort_limit_n": 20.0, "effort_rate_max_n_per_s": 1e6})
    c.command(-500.0)
    cm.update(0.0, 0.001)
    assert hw.command[0] == pytest.approx(-20.0)
    with pytest.raises(ValueError):
        c.command(float("nan"))


def test_bad_configuration_fails_init_with_a_message():
    with pytest.raises(ControllerError, match="unknown key"):
        make({"no_such_key": 1})
    with pytest.raises(ControllerError, match="joint_names"):
        make({"joint_names": ["joint_r"]})
    with pytest.raises(ControllerError, match="unknown joint"):
        make({"joint_names": ["joint_r", "joint_x"]})
    from wsg50.joint_effort_controller import JointEffortController
    c = JointEffortController("g")
    assert not c.init(FakeHardware(), {"effort_rate_max_n_per_s": -1.0})
    assert c.state is ControllerState.FAILED and "effort_rate_max" in c.message
    with pytest.raises(ControllerError, match="cannot start"):
        c.starting(0.0)

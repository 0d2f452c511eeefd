"""Controller loading by type key and the guarded lifecycle."""
import numpy as np
import pytest

from rovi_control import (CommandBuffer, ControllerError, ControllerManager, HardwareInterface, JointLimits,
                          JointStateController, controller_class)


class FakeHardware(HardwareInterface):
    """Three joints whose state the test sets; nothing to read or write."""

    def __init__(self, n=3):
        super().__init__([f"j{i}" for i in range(n)], [JointLimits(-1, 1, 1, 1)] * n, [0.0] * n)
        self.position[:] = np.arange(n, dtype=float)


def test_type_keys_resolve_by_convention():
    assert controller_class("rovi_control/JointStateController") is JointStateController
    for bad in ("JointStateController", "bullet_sim/jointStateController", "no_pkg/Foo", "bullet_sim/NoSuchController"):
        with pytest.raises(ControllerError):
            controller_class(bad)


def test_load_needs_a_type_and_a_unique_name():
    cm = ControllerManager(FakeHardware())
    with pytest.raises(ControllerError, match="no 'type'"):
        cm.load("js", {"publish_rate_hz": 10.0})
    cm.load("js", {"type": "rovi_control/JointStateController"})
    with pytest.raises(ControllerError, match="already loaded"):
        cm.load("js", {"type": "rovi_control/JointStateController"})
    with pytest.raises(ControllerError, match="failed to initialise"):
        cm.load("js2", {"type": "rovi_control/JointStateController", "publish_rate_hz": 0.0})


def test_joint_state_controller_samples_at_its_rate_in_sim_time():
    cm = ControllerManager(FakeHardware())
    c = cm.load("js", {"type": "rovi_control/JointStateController", "publish_rate_hz": 100.0})
    stamps = []
    c.set_sink(lambda t, names, q, qd, tau: stamps.append((t, list(names), q.copy())))
    cm.start(["js"], 0.0)
    for k in range(1000):
        cm.update(k * 0.001, 0.001)
    assert len(stamps) == 100
    np.testing.assert_allclose(np.diff([s[0] for s in stamps]), 0.01, atol=1e-9)
    assert stamps[0][1] == ["j0", "j1", "j2"] and stamps[0][2].tolist() == [0.0, 1.0, 2.0]
    cm.stop(["js"], 1.0)
    cm.update(1.0, 0.001)
    assert len(stamps) == 100 and cm.running == []


def test_command_buffer_hands_over_the_latest_value_once():
    buf = CommandBuffer(0)
    assert buf.read() == (0, False)
    buf.write(1)
    buf.write(2)
    assert buf.read() == (2, True)
    assert buf.read() == (2, False)


def test_command_buffer_sequence_numbers_tell_a_writer_whether_its_value_was_taken():
    buf = CommandBuffer(0)
    assert buf.current_seq == 0 and not buf.has_pending
    first = buf.write("a")
    second = buf.write("b")                 # replaces "a" before the loop read it
    assert second > first and buf.has_pending and buf.current_seq < first
    assert buf.read() == ("b", True) and buf.current_seq == second
    third = buf.write("c")
    buf.reset("idle")                        # a reset supersedes every earlier write
    assert buf.read() == ("idle", False) and buf.current_seq > third


def test_hardware_interface_checks_its_joints():
    hw = FakeHardware()
    assert hw.handle("j1").position == 1.0
    hw.handle("j2").set_command(0.5)
    assert hw.command.tolist() == [0.0, 0.0, 0.5]
    for bad in (lambda: hw.handle("nope"), lambda: hw.handle("j0", "velocity"),
                lambda: HardwareInterface(["a", "a"], [JointLimits(-1, 1, 1, 1)] * 2, [0.0] * 2),
                lambda: HardwareInterface(["a"], [], [0.0])):
        with pytest.raises(ControllerError):
            bad()
    with pytest.raises(NotImplementedError):
        hw.read()


def test_each_controller_names_its_ros_interface_lazily():
    from rovi_control import ros_interface_factory

    class Plain(JointStateController):
        ros_interface = None

    class Broken(JointStateController):
        ros_interface = "no_such_module_xyz:Adapter"

    class Malformed(JointStateController):
        ros_interface = "just_a_module"

    assert JointStateController.ros_interface == "rovi_control.ros_interface:JointStatePublisher"
    assert ros_interface_factory(Plain("p")) is None
    for bad in (Broken("b"), Malformed("m")):
        with pytest.raises(ControllerError, match="ros_interface"):
            ros_interface_factory(bad)

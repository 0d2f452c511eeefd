"""Controller loading by type key and the guarded lifecycle."""
import numpy as np
import pytest

from bullet_sim.controller_interface import CommandBuffer
from bullet_sim.controller_manager import ControllerManager, controller_class
from bullet_sim.exceptions import ControllerError
from bullet_sim.joint_state_controller import JointStateController
from bullet_sim.hardware import EFFORT_INTERFACE, JointHandle, JointLimits


class FakeHardware:
    interfaces = (EFFORT_INTERFACE,)

    def __init__(self, n=3):
        self.joint_names = [f"j{i}" for i in range(n)]
        self.position, self.velocity = np.arange(n, dtype=float), np.zeros(n)
        self.effort, self.command = np.zeros(n), np.zeros(n)
        self._h = {nm: JointHandle(self, nm, i, JointLimits(-1, 1, 1, 1), 0.0) for i, nm in enumerate(self.joint_names)}

    def handle(self, name, interface=EFFORT_INTERFACE):
        if interface not in self.interfaces:
            raise ControllerError(f"no interface {interface}")
        if name not in self._h:
            raise ControllerError(f"unknown joint {name}")
        return self._h[name]


def test_type_keys_resolve_by_convention():
    assert controller_class("bullet_sim/JointStateController") is JointStateController
    for bad in ("JointStateController", "bullet_sim/jointStateController", "no_pkg/Foo", "bullet_sim/NoSuchController"):
        with pytest.raises(ControllerError):
            controller_class(bad)


def test_load_needs_a_type_and_a_unique_name():
    cm = ControllerManager(FakeHardware())
    with pytest.raises(ControllerError, match="no 'type'"):
        cm.load("js", {"publish_rate_hz": 10.0})
    cm.load("js", {"type": "bullet_sim/JointStateController"})
    with pytest.raises(ControllerError, match="already loaded"):
        cm.load("js", {"type": "bullet_sim/JointStateController"})
    with pytest.raises(ControllerError, match="failed to initialise"):
        cm.load("js2", {"type": "bullet_sim/JointStateController", "publish_rate_hz": 0.0})


def test_joint_state_controller_samples_at_its_rate_in_sim_time():
    cm = ControllerManager(FakeHardware())
    c = cm.load("js", {"type": "bullet_sim/JointStateController", "publish_rate_hz": 100.0})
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

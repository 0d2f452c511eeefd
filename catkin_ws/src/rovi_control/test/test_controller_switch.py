"""ControllerManager switch/unload as ros_control's controller_manager, and the type listing (no ROS)."""
import numpy as np
import pytest

from rovi_control import ControllerError, ControllerManager, HardwareInterface, JointLimits
from rovi_control.controller_manager import BEST_EFFORT, STRICT, controller_types

JS = {"type": "rovi_control/JointStateController"}


class FakeHardware(HardwareInterface):
    def __init__(self, n=3):
        super().__init__([f"j{i}" for i in range(n)], [JointLimits(-1, 1, 1, 1)] * n, [0.0] * n)


def manager():
    cm = ControllerManager(FakeHardware())
    cm.load("js", JS)
    cm.load("js_again", JS)
    cm.start(["js"], 0.0)
    return cm


def test_strict_changes_nothing_unless_every_name_is_good():
    cm = manager()
    assert cm.switch(["js_again"], ["no_such"], STRICT, 1.0) == (False, "cannot stop 'no_such': not loaded")
    assert cm.running == ["js"]
    ok, message = cm.switch(["js_again", "no_such"], [], BEST_EFFORT, 1.0)
    assert ok and "no_such" in message and cm.running == ["js", "js_again"]
    assert cm.switch(["js"], [], STRICT, 1.0) == (False, "cannot start 'js': already running")
    assert cm.switch([], ["js"], STRICT, 2.0) == (True, "")
    assert cm.running == ["js_again"] and cm.get("js").state.value == "stopped"
    assert cm.switch(["js"], ["js"], STRICT, 2.0)[0] is False             # stop a stopped one
    assert cm.switch(["js_again"], ["js_again"], STRICT, 3.0) == (True, "")   # a restart
    assert cm.switch([], [], 7, 3.0)[0] is False


def test_claims_conflict_fails_in_both_strictness_modes():
    cm = ControllerManager(FakeHardware(2))
    a, b = cm.load("a", JS), cm.load("b", JS)
    a.claims_joints = b.claims_joints = True           # make the two read-only controllers claim their joints
    a.joint_names = b.joint_names = ["j0"]
    cm.start(["a"], 0.0)
    for strictness in (STRICT, BEST_EFFORT):
        ok, message = cm.switch(["b"], [], strictness, 1.0)
        assert not ok and "resource conflict" in message and "'j0'" in message
        assert cm.running == ["a"]
    assert cm.switch(["b"], ["a"], STRICT, 1.0) == (True, "")          # handing the joint over is fine
    assert cm.running == ["b"]


def test_unload_only_a_stopped_controller():
    cm = manager()
    with pytest.raises(ControllerError, match="is running"):
        cm.unload("js")
    cm.unload("js_again")
    assert cm.names == ["js"]
    with pytest.raises(ControllerError, match="no controller 'js_again'"):
        cm.unload("js_again")
    cm.load("js_again", JS)                      # loadable again under the same name
    assert cm.type_of("js_again") == "rovi_control/JointStateController"


def test_update_runs_only_the_running_controllers_after_a_switch():
    cm = manager()
    samples = []
    cm.get("js_again").set_sink(lambda *s: samples.append(s[0]))
    for k in range(20):
        cm.update(k * 0.001, 0.001)
    assert samples == []
    cm.switch(["js_again"], ["js"], STRICT, 0.02)
    for k in range(20, 40):
        cm.update(k * 0.001, 0.001)
    assert samples and np.isclose(samples[0], 0.02)


def test_controller_types_lists_the_classes_named_after_their_module():
    types = controller_types(["rovi_control", "no_such_package"])
    assert types == ["rovi_control/JointStateController"]

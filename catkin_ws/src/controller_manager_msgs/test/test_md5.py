"""The workspace's controller_manager_msgs is wire-compatible with ros_control noetic's (0.20).

ROS 1 peers connect only when the md5sums of their types agree (tests/test_msg_md5.py says why). Every type this
package generates is compared with the upstream value pinned below, read from code other people generated from the
upstream package (not from this workspace):

- ROSSERIAL: rosserial ros_lib headers (``getMD5()``, messages and each service's request and response) generated
  from noetic's controller_manager_msgs, stanfordroboticsclub/StanfordQuadruped @
  4d1acb72bc2665ff70e1403e288df10dde7c3d0e, ``dingo_nano/libraries/ros_lib/controller_manager_msgs/<Type>.h``
  (the same source tests/test_msg_md5.py pins control_msgs from).
- GENMSG: the service md5sums (which rosserial does not carry), genmsg's ``compute_md5`` over the upstream .srv
  files of ros-controls/ros_control @ 633c3746a9b109056658b862ff7d765cc85ec9da (noetic-devel, 0.20.0),
  ``controller_manager_msgs/srv/*.srv``; their request and response md5sums equal ROSSERIAL's, and
  SwitchController's (b29a7abc...) is also the one gennodejs and roseus code of noetic builds carries.
The JointTrajectoryControllerState md5sum (control_msgs) is pinned in tests/test_msg_md5.py.
"""
import importlib

import pytest

ROSSERIAL = "rosserial ros_lib, stanfordroboticsclub/StanfordQuadruped@4d1acb7"
GENMSG = "genmsg over ros-controls/ros_control@633c374 (noetic-devel)"

MESSAGES = {
    "controller_manager_msgs/ControllerState": "aeb6b261d97793ab74099a3740245272",
    "controller_manager_msgs/ControllerStatistics": "697780c372c8d8597a1436d0e2ad3ba8",
    "controller_manager_msgs/ControllersStatistics": "a154c347736773e3700d1719105df29d",
    "controller_manager_msgs/HardwareInterfaceResources": "f25b55cbf1d1f76e82e5ec9e83f76258",
}

EMPTY = "d41d8cd98f00b204e9800998ecf8427e"      # no fields
OK = "6f6da3883749771fac40d6deb24a8c02"         # bool ok
# type -> (service md5sum [GENMSG], request md5sum [ROSSERIAL], response md5sum [ROSSERIAL])
SERVICES = {
    "controller_manager_msgs/ListControllers": ("1341feb2e63fa791f855565d0da950d8", EMPTY,
                                                "1341feb2e63fa791f855565d0da950d8"),
    "controller_manager_msgs/ListControllerTypes": ("c1d4cd11aefa9f97ba4aeb5b33987f4e", EMPTY,
                                                    "c1d4cd11aefa9f97ba4aeb5b33987f4e"),
    "controller_manager_msgs/LoadController": ("647e5c54b8d6468952d8d31f1efe96c0",
                                               "c1f3d28f1b044c871e6eff2e9fc3c667", OK),
    "controller_manager_msgs/UnloadController": ("647e5c54b8d6468952d8d31f1efe96c0",
                                                 "c1f3d28f1b044c871e6eff2e9fc3c667", OK),
    "controller_manager_msgs/SwitchController": ("b29a7abc673b2c54c14b54e50f8d06a5",
                                                 "36d99a977432b71d4bf16ce5847949d7", OK),
    "controller_manager_msgs/ReloadControllerLibraries": ("40e8c411fd1797d2e2c486018f846040",
                                                          "18442b59be9479097f11c543bddbac62", OK),
}


def _load(type_name, kind):
    package, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


@pytest.mark.parametrize("type_name", sorted(MESSAGES))
def test_message_md5_equals_upstream(type_name):
    cls = _load(type_name, "msg")
    assert cls._type == type_name
    assert cls._md5sum == MESSAGES[type_name], f"{type_name}: md5 {cls._md5sum}, upstream {MESSAGES[type_name]} " \
                                               f"({ROSSERIAL})"


@pytest.mark.parametrize("type_name", sorted(SERVICES))
def test_service_md5_equals_upstream(type_name):
    cls = _load(type_name, "srv")
    got = (cls._md5sum, cls._request_class._md5sum, cls._response_class._md5sum)
    assert got == SERVICES[type_name], f"{type_name}: md5 (srv, request, response) {got}, upstream " \
                                       f"{SERVICES[type_name]} ({GENMSG}; {ROSSERIAL})"


def test_switch_controller_keeps_ros_controls_constants_and_fields():
    req = _load("controller_manager_msgs/SwitchController", "srv")._request_class
    assert (req.BEST_EFFORT, req.STRICT) == (1, 2)
    assert req.__slots__ == ["start_controllers", "stop_controllers", "strictness", "start_asap", "timeout"]


def test_every_provided_type_is_pinned():
    provided = set()
    for kind in ("msg", "srv"):
        module = importlib.import_module(f"controller_manager_msgs.{kind}")
        for name in dir(module):
            type_name = getattr(getattr(module, name), "_type", None)
            if isinstance(type_name, str) and not name.endswith(("Request", "Response")):
                provided.add(type_name)
    assert provided == set(MESSAGES) | set(SERVICES)

"""bullet_sim_node on a private master: every service refuses what is beyond its limits (docs/CONTRACTS.md "Limits")
and changes nothing then, a ~step far beyond the limit does not hang the node, and SIGINT/SIGTERM stop it in the
middle of a long step or a trajectory.

This process never calls rospy.init_node (service proxies need no node); the trajectory client runs in a
subprocess. Every process is started in a session of its own and its whole group is killed on teardown.
"""
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

rospy = pytest.importorskip("rospy")
import rosgraph  # noqa: E402
from gazebo_msgs.msg import ModelState  # noqa: E402
from gazebo_msgs.srv import (DeleteModel, GetLinkState, GetModelState, GetWorldProperties, SetModelState,  # noqa: E402
                             SpawnModel)
from geometry_msgs.msg import Pose  # noqa: E402

import rovi_msgs.srv as rs  # noqa: E402
import rospkg  # noqa: E402
from ros_utils.testing import LoopbackRoscore, stop_process_tree  # noqa: E402

PKG = Path(__file__).resolve().parents[1]
NODE = PKG / "scripts" / "bullet_sim_node"
EXIT_BOUND_S = 20.0         # what the tests assert; the node takes well under 2 s (measured, see the report)
READY_TIMEOUT_S = 120.0     # a bound on waiting for the node under load, not a measurement


def package_path(name):
    return Path(rospkg.RosPack().get_path(name))


def _set_params(node_params):
    master = rosgraph.Master("/test_node_limits")
    urdf = subprocess.run(["xacro", str(package_path("ur5_description") / "urdf" / "ur5.urdf.xacro")],
                          capture_output=True, text=True, check=True, timeout=120).stdout
    master.setParam("/use_sim_time", True)
    master.setParam("/robot_description", urdf)
    for key, value in yaml.safe_load((package_path("wsg50") / "config" / "wsg50.yaml").read_text()).items():
        master.setParam(f"/{key}", value)
    master.setParam("/bullet_sim/physics", yaml.safe_load((PKG / "config" / "physics.yaml").read_text()))
    master.setParam("/bullet_sim/controllers", yaml.safe_load((PKG / "config" / "controllers.yaml").read_text()))
    for key, value in node_params.items():
        master.setParam(f"/bullet_sim/{key}", value)


def _kill_group(process):
    """End the process and everything below it (ros_utils.testing's one rule), waiting for all of them."""
    stop_process_tree(process)


def _group_gone(pgid):
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


class _Node:
    """bullet_sim_node with ``params`` on the current (private) master; ``srv(name, type)`` a proxy."""

    def __init__(self, **params):
        _set_params(dict(dict(objects=False, obstacles=True, real_time_factor=0.0), **params))
        self.process = subprocess.Popen([sys.executable, str(NODE), "__name:=bullet_sim"], env=dict(os.environ),
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True)
        try:
            rospy.wait_for_service("/bullet_sim/step", timeout=READY_TIMEOUT_S)
            self.srv("/gazebo/get_world_properties", GetWorldProperties).wait_for_service(READY_TIMEOUT_S)
        except Exception:
            _kill_group(self.process)
            raise

    @staticmethod
    def srv(name, srv_type):
        return rospy.ServiceProxy(name, srv_type)

    def world(self):
        return self.srv("/gazebo/get_world_properties", GetWorldProperties)()

    def close(self):
        _kill_group(self.process)


@pytest.fixture(scope="module")
def node():
    with LoopbackRoscore():
        n = _Node(paused=True)
        try:
            yield n
        finally:
            n.close()


def _state(node, name):
    res = node.srv("/gazebo/get_model_state", GetModelState)(model_name=name)
    assert res.success, res.status_message
    p, q = res.pose.position, res.pose.orientation
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w)


# --- ~step ------------------------------------------------------------------------------------------------------
def test_a_step_of_2_pow_32_minus_1_is_refused_and_the_node_still_works(node):
    step = node.srv("/bullet_sim/step", rs.Step)
    t0 = node.world().sim_time
    res = step(steps=2 ** 32 - 1)
    assert not res.success
    assert "max_steps_per_call" in res.status_message and "[0, 100000]" in res.status_message
    assert node.world().sim_time == t0 and _state(node, "crate1")
    res = step(steps=10)
    assert res.success and res.sim_time == pytest.approx(t0 + 0.010, abs=1e-9)


def test_a_step_while_running_is_refused(node):
    from std_srvs.srv import Empty
    node.srv("/gazebo/unpause_physics", Empty)()
    try:
        res = node.srv("/bullet_sim/step", rs.Step)(steps=5)
        assert not res.success and "paused" in res.status_message
    finally:
        node.srv("/gazebo/pause_physics", Empty)()


# --- spawn, set_model_state, delete_model, get_link_state -------------------------------------------------------
def _pose(x=0.3, y=1.0, z=0.8):
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    pose.orientation.w = 1.0
    return pose


@pytest.mark.parametrize("name, xml, pose, match", [
    ("milk9", "<robot name='milk'>" + " " * (1 << 20) + "</robot>", _pose(), "limit of 1048576"),
    ("../../etc/passwd", "milk", _pose(), "1 to 64 letters"),
    ("m" * 65, "milk", _pose(), "1 to 64 letters"),
    ("milk9", "milk", _pose(x=float("nan")), "NaN|finite"),
    ("milk9", "milk", _pose(x=1e7), "beyond"),
    ("milk9", '<!DOCTYPE r [<!ENTITY a "x">]><robot name="&a;"/>', _pose(), "ENTITY"),
])
def test_a_bad_spawn_is_refused_and_changes_nothing(node, name, xml, pose, match):
    before = sorted(node.world().model_names)
    res = node.srv("/gazebo/spawn_urdf_model", SpawnModel)(model_name=name, model_xml=xml, initial_pose=pose,
                                                            reference_frame="world")
    assert not res.success
    assert re.search(match, res.status_message), res.status_message
    assert len(res.status_message) < 400                       # never the whole value quoted back
    assert sorted(node.world().model_names) == before


@pytest.mark.parametrize("field, value, match", [
    ("x", float("nan"), "NaN|finite"), ("x", 1e7, "beyond"), ("vx", float("inf"), "twist"), ("vx", 1e9, "twist")])
def test_a_bad_set_model_state_is_refused_and_the_model_stays(node, field, value, match):
    before = _state(node, "crate1")
    state = ModelState(model_name="crate1", pose=_pose(*before[:3]), reference_frame="world")
    if field == "x":
        state.pose.position.x = value
    else:
        state.twist.linear.x = value
    res = node.srv("/gazebo/set_model_state", SetModelState)(model_state=state)
    assert not res.success and re.search(match, res.status_message), res.status_message
    assert _state(node, "crate1") == before


def test_unknown_models_links_and_the_robot_are_refused(node):
    before = sorted(node.world().model_names)
    res = node.srv("/gazebo/get_model_state", GetModelState)(model_name="x" * 200_000)
    assert not res.success and len(res.status_message) < 500           # the name is not quoted back whole
    res = node.srv("/gazebo/delete_model", DeleteModel)(model_name="ur5")
    assert not res.success and "cannot be deleted" in res.status_message
    res = node.srv("/gazebo/set_model_state", SetModelState)(
        model_state=ModelState(model_name="nobody", pose=_pose(), reference_frame="world"))
    assert not res.success and "nobody" in res.status_message
    res = node.srv("/gazebo/get_link_state", GetLinkState)(link_name="ur5::no_link", reference_frame="world")
    assert not res.success and "no_link" in res.status_message
    assert sorted(node.world().model_names) == before


# --- sensors ----------------------------------------------------------------------------------------------------
def test_capture_of_an_unknown_sensor_is_refused(node):
    res = node.srv("/bullet_sim/capture", rs.Capture)(sensor="lidar")
    assert not res.success and "lidar" in res.status_message and "kinect" in res.status_message


@pytest.mark.parametrize("depth, intensity", [(float("nan"), 0.0), (-0.001, 0.0), (1.0, 0.0), (0.0, 1000.0),
                                              (0.0, float("inf"))])
def test_bad_sensor_noise_is_refused(node, depth, intensity):
    res = node.srv("/bullet_sim/set_sensor_noise", rs.SetSensorNoise)(kinect_depth_sigma_m=depth,
                                                                      camera_intensity_sigma=intensity, seed=1)
    assert not res.success and "kinect_depth_sigma_m in [0, 0.1]" in res.status_message
    ok = node.srv("/bullet_sim/set_sensor_noise", rs.SetSensorNoise)(kinect_depth_sigma_m=0.002,
                                                                     camera_intensity_sigma=10.0, seed=2 ** 32 - 1)
    assert ok.success, ok.status_message


# --- shutdown -----------------------------------------------------------------------------------------------------
def _stop_and_time(n, sig):
    """Send ``sig`` to the node; returns (seconds until it exited, its exit code). Asserts nothing is left."""
    t0 = time.monotonic()
    os.kill(n.process.pid, sig)
    try:
        code = n.process.wait(timeout=EXIT_BOUND_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"bullet_sim_node still running {EXIT_BOUND_S} s after {signal.Signals(sig).name}")
    exit_s = time.monotonic() - t0
    deadline = time.monotonic() + EXIT_BOUND_S
    while not _group_gone(n.process.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _group_gone(n.process.pid), "a process of the node's group outlived it"
    print(f"bullet_sim_node exit after {signal.Signals(sig).name}: {exit_s:.3f} s")
    return exit_s, code


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_in_the_middle_of_a_long_step_stops_the_node(sig):
    with LoopbackRoscore():
        n = _Node(paused=True, sensors_enabled=False)
        try:
            out = []
            step = n.srv("/bullet_sim/step", rs.Step)

            def call():
                try:
                    out.append(step(steps=100000))
                except Exception as e:         # the node may go before it answers
                    out.append(e)
            caller = threading.Thread(target=call, daemon=True)
            caller.start()
            deadline = time.monotonic() + READY_TIMEOUT_S
            while n.world().sim_time < 0.2:      # served between the step's chunks
                assert time.monotonic() < deadline and caller.is_alive()
                time.sleep(0.02)
            exit_s, code = _stop_and_time(n, sig)
            caller.join(EXIT_BOUND_S)
            assert code == 0
            assert out and not (getattr(out[0], "success", False) and out[0].sim_time >= 100.0)
        finally:
            n.close()


_TRAJECTORY_CLIENT = r'''
import actionlib, rospy, sys
from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint
rospy.init_node("trajectory_client", disable_signals=True)
ns = "/ur5_joint_position_controller/follow_joint_trajectory"
client = actionlib.SimpleActionClient(ns, FollowJointTrajectoryAction)
assert client.wait_for_server(rospy.Duration(120))
js = rospy.wait_for_message("/joint_states", JointState, timeout=120)
names = ["joint%d" % i for i in range(1, 7)]
q = [js.position[js.name.index(j)] for j in names]
q[0] += 0.3
goal = FollowJointTrajectoryGoal()
goal.trajectory.joint_names = names
goal.trajectory.points = [JointTrajectoryPoint(positions=q, time_from_start=rospy.Duration(60.0))]
active = []
client.send_goal(goal, active_cb=lambda: active.append(1), feedback_cb=lambda fb: active.append(2))
while 2 not in active:
    rospy.sleep(0.05)
print("active", flush=True)
client.wait_for_result(rospy.Duration(300))
'''


def test_sigterm_in_the_middle_of_a_trajectory_stops_the_node():
    with LoopbackRoscore():
        n = _Node(paused=False, real_time_factor=1.0, sensors_enabled=False)
        client = subprocess.Popen([sys.executable, "-c", _TRAJECTORY_CLIENT], stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        try:
            line = client.stdout.readline()          # blocks until the goal is active (or the client dies)
            assert line.strip() == "active"
            exit_s, code = _stop_and_time(n, signal.SIGTERM)
            assert code == 0
        finally:
            _kill_group(client)
            n.close()


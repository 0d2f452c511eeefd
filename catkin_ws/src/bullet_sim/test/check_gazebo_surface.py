#!/usr/bin/env python3
"""rostest checker of the simulator's Gazebo surface as a Gazebo user meets it (gazebo_surface.test,
gazebo_namespace.test): every gazebo_msgs service and topic under ~namespace (and none under the other one), clients
that carry the upstream md5sums connect (pinned in tests/test_msg_md5.py), /clock runs on while paused with sim time
standing still, SpawnModel from a URDF or SDF string (the body exists, has the text's mass, falls and rests as
physics says), and set_link_state as service and topic. The simulation starts paused and advances only by ~step, so
everything measured is in sim time; wall-clock limits are generous timeouts, never measurements.

Private parameters: namespace (default /gazebo), other_namespace (where nothing may be served; default /gazebo if
namespace is not, else none).
"""
import argparse
import importlib.util
import sys
import threading
import time
import unittest
from pathlib import Path

import numpy as np
import rosgraph
import rospy
import rostest
from gazebo_msgs.msg import LinkState, LinkStates, ModelStates
from gazebo_msgs.srv import (DeleteModel, GetLinkProperties, GetLinkState, GetModelState, GetWorldProperties,
                             SetLinkState, SetModelState, SpawnModel)
from geometry_msgs.msg import Pose
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Empty

import rovi_msgs.srv as rs
from ros_utils import transforms as tf

WALL_TIMEOUT_S = 60.0          # a bound on waiting, never a measurement
G = 9.80665                    # bullet_sim's default gravity [m/s^2]
DT = 0.001                     # its default step [s]
SERVICES = {"get_model_state": GetModelState, "set_model_state": SetModelState, "spawn_urdf_model": SpawnModel,
            "spawn_sdf_model": SpawnModel, "delete_model": DeleteModel, "get_world_properties": GetWorldProperties,
            "get_link_state": GetLinkState, "set_link_state": SetLinkState, "get_link_properties": GetLinkProperties,
            "pause_physics": Empty, "unpause_physics": Empty, "reset_world": Empty}
TOPICS = {"model_states": ModelStates, "link_states": LinkStates}            # published
SUBSCRIBED = {"set_model_state": "gazebo_msgs/ModelState", "set_link_state": "gazebo_msgs/LinkState"}
# a 0.1 x 0.2 x 0.3 m box of 2.5 kg, its frame at the bottom centre
BOX_URDF = ('<robot name="box"><link name="box_link"><inertial><origin xyz="0 0 0.15"/><mass value="2.5"/>'
            '<inertia ixx="0.0270833" ixy="0" ixz="0" iyy="0.0208333" iyz="0" izz="0.0104167"/></inertial>'
            '<collision><origin xyz="0 0 0.15"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>'
            '<visual><origin xyz="0 0 0.15"/><geometry><box size="0.1 0.2 0.3"/></geometry></visual></link></robot>')
# a 0.2 x 0.15 x 0.1 m box of 1.2 kg as an SDF model (a box: with the node's 2 mm contact-breaking threshold some
# drops of a cylinder never come to rest, see README.md)
CRATE_SDF = ('<sdf version="1.6"><model name="crate_x"><link name="body"><inertial><pose>0 0 0.05 0 0 0</pose>'
             '<mass>1.2</mass><inertia><ixx>0.00325</ixx><iyy>0.005</iyy><izz>0.00625</izz><ixy>0</ixy><ixz>0</ixz>'
             '<iyz>0</iyz></inertia></inertial><collision name="c"><pose>0 0 0.05 0 0 0</pose><geometry><box>'
             '<size>0.2 0.15 0.1</size></box></geometry></collision></link></model></sdf>')
# on the ground, clear of the cell (the table spans about y 0..1.2 m). Not much farther out: on the 10 m ground slab
# 3.5 m from its centre, with the node's 2 mm contact-breaking threshold, a resting cylinder keeps jittering
FREE_XY = (1.0, -1.0)


def _upstream_pins():
    """MESSAGES and SERVICES of tests/test_msg_md5.py: the md5sums read from other people's builds of upstream."""
    path = Path(__file__).resolve().parents[4] / "tests" / "test_msg_md5.py"
    spec = importlib.util.spec_from_file_location("upstream_md5", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.MESSAGES, module.SERVICES


def _with_md5(cls, md5):
    """A client class that says ``md5`` on the wire, as a client built from upstream gazebo_msgs would."""
    return type(cls.__name__, (cls,), {"_md5sum": md5})


def _pose(x, y, z):
    p = Pose()
    p.position.x, p.position.y, p.position.z, p.orientation.w = x, y, z, 1.0
    return p


class GazeboSurface(unittest.TestCase):
    ns = "/gazebo"
    other_ns = None

    @classmethod
    def setUpClass(cls):
        rospy.wait_for_service(f"{cls.ns}/get_world_properties", timeout=WALL_TIMEOUT_S)
        rospy.wait_for_service("/bullet_sim/step", timeout=WALL_TIMEOUT_S)

    def srv(self, name):
        return rospy.ServiceProxy(f"{self.ns}/{name}", SERVICES[name])

    def step(self, n):
        res = rospy.ServiceProxy("/bullet_sim/step", rs.Step)(steps=n)
        self.assertTrue(res.success, res.status_message)
        return res.sim_time

    def wait(self, condition, what):
        end = time.monotonic() + WALL_TIMEOUT_S
        while not condition():
            self.assertLess(time.monotonic(), end, f"{what} within {WALL_TIMEOUT_S} s (wall)")
            time.sleep(0.02)

    def wait_message(self, topic, cls, what):
        """A message of ``cls`` on ``topic``, stepping the paused simulation (the states go out every 20 steps)."""
        got = []
        sub = rospy.Subscriber(topic, cls, got.append)
        try:
            end = time.monotonic() + WALL_TIMEOUT_S
            while not got:
                self.assertLess(time.monotonic(), end, f"{what} within {WALL_TIMEOUT_S} s (wall)")
                self.step(20)
                time.sleep(0.05)
        finally:
            sub.unregister()
        return got[0]

    # --- names -------------------------------------------------------------------------------------------------
    def test_every_service_and_topic_is_under_the_namespace(self):
        master = rosgraph.Master("/check_gazebo_surface")
        for name in SERVICES:
            rospy.wait_for_service(f"{self.ns}/{name}", timeout=WALL_TIMEOUT_S)
        for name, cls in TOPICS.items():                   # a subscriber sees it published, with the right type
            msg = self.wait_message(f"{self.ns}/{name}", cls, f"a message on {self.ns}/{name}")
            self.assertIn("table" if name == "model_states" else "ur5::", " ".join(msg.name))
        publishers, subscribers, services = master.getSystemState()
        topics = dict(master.getTopicTypes())
        for name, type_name in SUBSCRIBED.items():
            topic = f"{self.ns}/{name}"
            self.assertIn(topic, [t for t, nodes in subscribers if "/bullet_sim" in nodes], topic)
            self.assertEqual(topics.get(topic), type_name)
        if self.other_ns:
            stray = [s for s, _ in services if s.startswith(self.other_ns + "/")]
            stray += [t for t, _ in publishers + subscribers if t.startswith(self.other_ns + "/")]
            self.assertEqual(stray, [], f"served under {self.other_ns} as well")

    # --- md5sums -------------------------------------------------------------------------------------------------
    def test_clients_with_the_upstream_md5sums_connect_and_others_are_refused(self):
        messages, services = _upstream_pins()
        for name, cls in SERVICES.items():                 # a reply (here a harmless failure) proves the handshake
            if cls is not Empty:
                proxy = rospy.ServiceProxy(f"{self.ns}/{name}", _with_md5(cls, services[cls._type][0]))
                proxy(cls._request_class())
                proxy.close()
        wrong = rospy.ServiceProxy(f"{self.ns}/get_world_properties", _with_md5(GetWorldProperties, "0" * 32))
        with self.assertRaises(rospy.ServiceException):
            wrong()
        for name, cls in TOPICS.items():
            self.wait_message(f"{self.ns}/{name}", _with_md5(cls, messages[cls._type][0]),
                              f"{name} with the upstream md5sum")

    # --- /clock while paused ---------------------------------------------------------------------------------
    def test_clock_runs_while_paused_with_sim_time_standing_still(self):
        t0 = self.step(0)
        got, lock = [], threading.Lock()

        def on_clock(msg):
            with lock:
                got.append(msg.clock.to_sec())
        sub = rospy.Subscriber("/clock", Clock, on_clock, tcp_nodelay=True)
        try:
            self.wait(lambda: len(got) >= 5, "5 /clock messages while paused")
            with lock:
                paused = list(got)
            self.assertEqual(set(paused), {t0}, "sim time moved while paused")
            self.assertEqual(self.srv("get_world_properties")().sim_time, t0)
            t1 = self.step(10)                             # the clock follows a step, and then stands again
            self.assertAlmostEqual(t1 - t0, 10 * DT, places=9)
            with lock:
                n = len(got)
            self.wait(lambda: len(got) >= n + 3, "3 more /clock messages after the step")
            with lock:
                self.assertEqual(got[-1], t1)
        finally:
            sub.unregister()

    # --- SpawnModel from a text ------------------------------------------------------------------------------
    def _fall_and_rest(self, name, z0):
        """Free fall for 0.2 s, undamped as in Gazebo: what semi-implicit Euler gives, z0 - g dt^2 n (n + 1) / 2;
        then at rest with its bottom on the ground."""
        get = rospy.ServiceProxy(f"{self.ns}/get_model_state", GetModelState)
        n = 200
        self.step(n)
        fall_m = z0 - get(model_name=name, relative_entity_name="world").pose.position.z
        self.assertAlmostEqual(fall_m / (G * DT ** 2 * n * (n + 1) / 2), 1.0, delta=1e-9)
        self.step(2500)
        res = get(model_name=name, relative_entity_name="world")
        self.assertAlmostEqual(res.pose.position.z, 0.0, delta=2e-3)
        v = res.twist.linear
        self.assertLess(np.linalg.norm([v.x, v.y, v.z]), 1e-2)

    def test_spawn_urdf_string_is_that_body_with_its_mass_falling_and_resting(self):
        z0 = 0.5
        res = self.srv("spawn_urdf_model")(model_name="box1", model_xml=BOX_URDF, robot_namespace="",
                                           initial_pose=_pose(*FREE_XY, z0), reference_frame="world")
        self.assertTrue(res.success, res.status_message)
        try:
            self.assertIn("box1", self.srv("get_world_properties")().model_names)
            props = self.srv("get_link_properties")(link_name="box1::box_link")
            self.assertTrue(props.success, props.status_message)
            self.assertAlmostEqual(props.mass, 2.5, places=9)
            self.assertAlmostEqual(props.com.position.z, 0.15, places=9)
            np.testing.assert_allclose([props.ixx, props.iyy, props.izz], [0.0270833, 0.0208333, 0.0104167],
                                       rtol=1e-6)
            self._fall_and_rest("box1", z0)
        finally:
            self.srv("delete_model")(model_name="box1")

    def test_spawn_sdf_string_is_that_body_with_its_mass_falling_and_resting(self):
        z0 = 0.4
        res = self.srv("spawn_sdf_model")(model_name="crate9", model_xml=CRATE_SDF, robot_namespace="",
                                          initial_pose=_pose(FREE_XY[0] + 0.5, FREE_XY[1], z0), reference_frame="")
        self.assertTrue(res.success, res.status_message)
        try:
            props = self.srv("get_link_properties")(link_name="crate9::body")
            self.assertTrue(props.success, props.status_message)
            self.assertAlmostEqual(props.mass, 1.2, places=9)
            np.testing.assert_allclose([props.ixx, props.iyy, props.izz], [0.00325, 0.005, 0.00625], rtol=1e-6)
            self._fall_and_rest("crate9", z0)
        finally:
            self.srv("delete_model")(model_name="crate9")

    def test_our_model_names_still_spawn_our_models(self):
        res = self.srv("spawn_urdf_model")(model_name="milk7", model_xml="milk", robot_namespace="",
                                           initial_pose=_pose(FREE_XY[0], FREE_XY[1] + 0.5, 0.0),
                                           reference_frame="world")
        self.assertTrue(res.success, res.status_message)
        try:
            props = self.srv("get_link_properties")(link_name="milk7::milk_link")
            self.assertAlmostEqual(props.mass, 1.011, places=6)
        finally:
            self.srv("delete_model")(model_name="milk7")

    # --- set_link_state ----------------------------------------------------------------------------------------
    def test_set_link_state_as_service_and_topic_moves_a_model_by_its_link(self):
        self.assertTrue(self.srv("spawn_urdf_model")(model_name="box2", model_xml=BOX_URDF, robot_namespace="",
                                                     initial_pose=_pose(FREE_XY[0] - 0.5, FREE_XY[1], 0.0),
                                                     reference_frame="world").success)
        get = rospy.ServiceProxy(f"{self.ns}/get_link_state", GetLinkState)
        try:
            target = _pose(FREE_XY[0] - 0.5, FREE_XY[1] + 0.3, 0.0)
            res = self.srv("set_link_state")(link_state=LinkState(link_name="box2::box_link", pose=target,
                                                                  reference_frame="world"))
            self.assertTrue(res.success, res.status_message)
            got = tf.from_pose_msg(get(link_name="box2::box_link", reference_frame="world").link_state.pose)
            np.testing.assert_allclose(got, tf.from_pose_msg(target), atol=1e-9)
            bad = self.srv("set_link_state")(link_state=LinkState(link_name="box2::nolink", pose=target))
            self.assertFalse(bad.success)
            self.assertIn("no link", bad.status_message)
            pub = rospy.Publisher(f"{self.ns}/set_link_state", LinkState, queue_size=1, latch=True)
            target2 = _pose(FREE_XY[0] - 0.5, FREE_XY[1] + 0.6, 0.0)
            pub.publish(LinkState(link_name="box2::box_link", pose=target2, reference_frame="world"))

            def moved():
                p = get(link_name="box2::box_link", reference_frame="world").link_state.pose.position
                return abs(p.y - target2.position.y) < 1e-9
            self.wait(moved, "set_link_state topic applied")
            pub.unregister()
        finally:
            self.srv("delete_model")(model_name="box2")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.parse_known_args(rospy.myargv(argv)[1:])        # rostest adds --gtest_output=...; nothing of ours
    rospy.init_node("check_gazebo_surface")
    GazeboSurface.ns = rospy.get_param("~namespace", "/gazebo").rstrip("/")
    default_other = "/gazebo" if GazeboSurface.ns != "/gazebo" else ""
    GazeboSurface.other_ns = rospy.get_param("~other_namespace", default_other).rstrip("/") or None
    rostest.rosrun("bullet_sim", "check_gazebo_surface", GazeboSurface, sysargs=argv)


if __name__ == "__main__":
    main(sys.argv)

#!/usr/bin/env python3
"""rostest checker of the headless workcell (see workcell.test), through the standard interfaces: gazebo_msgs services
under /gazebo, control_msgs actions, sensor topics; no assertion on a wall-clock rate (it must hold on a loaded
machine): wall-clock limits are generous timeouts only, everything measured is in sim time."""
import math
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from gazebo_msgs.msg import ContactsState, ModelStates
from gazebo_msgs.srv import GetModelState, GetWorldProperties, SpawnModel
from geometry_msgs.msg import Point, Pose, Quaternion
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState
from std_srvs.srv import SetBool
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

import rovi_models
import rovi_msgs.srv as rs
import ur5_description
import wsg50
from ros_utils import transforms as tf
from ros_utils.sim_client import Sim, SimClientError, Ur5, Wsg50, image_to_array

from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER

TOPICS = ["/clock", "/joint_states", "/bullet_sim/model_states", "/gazebo/model_states", "/bullet_sim/contacts",
          "/tf_static", "/tf", "/ur5_joint_position_controller/state",
          "/ur5_joint_position_controller/follow_joint_trajectory/status", "/camera/image_raw", "/camera/camera_info",
          "/kinect/color/image_raw", "/kinect/depth/image_raw", "/kinect/depth/points", "/stereo/left/image_raw",
          "/stereo/right/camera_info"]
HOME = list(ur5_description.HOME_Q_RAD)
WALL_TIMEOUT_S = 60.0          # only a bound on waiting for a condition, never a measurement


class _Recorder:
    """Every message of a topic while recording (a deep queue, or an unbounded one with queue_size=None, and
    tcp_nodelay: a loaded machine must not drop)."""

    def __init__(self, topic, msg_class, queue_size=1000):
        self.msgs, self._lock, self.recording = [], threading.Lock(), True
        self._sub = rospy.Subscriber(topic, msg_class, self._cb, queue_size=queue_size, tcp_nodelay=True,
                                     buff_size=2 ** 24)

    def _cb(self, msg):
        with self._lock:
            if self.recording:
                self.msgs.append(msg)

    def count(self):
        with self._lock:
            return len(self.msgs)

    def wait_count(self, n, what):
        end = time.monotonic() + WALL_TIMEOUT_S
        while self.count() < n:
            if time.monotonic() > end or rospy.is_shutdown():
                raise AssertionError(f"{what}: {self.count()} of {n} messages within {WALL_TIMEOUT_S} s (wall)")
            time.sleep(0.01)
        with self._lock:
            return list(self.msgs)

    def wait_quiet(self, quiet_s=1.0):
        """Until no message came for ``quiet_s`` of wall time (what was in flight has arrived)."""
        end = time.monotonic() + WALL_TIMEOUT_S
        n, since = self.count(), time.monotonic()
        while time.monotonic() - since < quiet_s and time.monotonic() < end:
            time.sleep(0.05)
            if self.count() != n:
                n, since = self.count(), time.monotonic()

    def close(self):
        self.recording = False
        self._sub.unregister()


class CheckWorkcell(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_workcell")
        cls.sim = Sim()
        rospy.wait_for_service("/gazebo/get_model_state", timeout=WALL_TIMEOUT_S)
        rospy.wait_for_service("/bullet_sim/step", timeout=WALL_TIMEOUT_S)

    def test_every_topic_is_advertised(self):
        end = time.monotonic() + WALL_TIMEOUT_S
        while True:
            advertised = {t for t, _ in rospy.get_published_topics()}
            missing = [t for t in TOPICS if t not in advertised]
            if not missing or time.monotonic() > end:
                break
            time.sleep(0.1)
        self.assertEqual(missing, [])

    def test_clock_advances_and_joint_states_at_their_sim_rate(self):
        """/joint_states at ~joint_states_rate_hz of SIM time: the messages stamped inside a window of /clock number
        window x rate, within a tolerance; stamps strictly increasing. Nothing here depends on wall time (the
        subscriber's queue is unbounded, so a starved checker receives late, never fewer)."""
        rate_hz = rospy.get_param("~joint_states_rate_hz")
        window_s, tolerance = 2.0, 0.1                         # +-10 % (and one message) of the expected count
        recorder = _Recorder("/joint_states", JointState, queue_size=None)
        try:
            recorder.wait_count(1, "/joint_states")
            t0 = rospy.wait_for_message("/clock", Clock, timeout=WALL_TIMEOUT_S).clock.to_sec()
            rospy.sleep(window_s)                              # sim time
            t1 = rospy.wait_for_message("/clock", Clock, timeout=WALL_TIMEOUT_S).clock.to_sec()
            # Messages of one connection arrive in order: once one is stamped after t1, the window is complete.
            end = time.monotonic() + WALL_TIMEOUT_S
            while not recorder.msgs or recorder.msgs[-1].header.stamp.to_sec() <= t1:
                self.assertLess(time.monotonic(), end, f"no /joint_states stamped after {t1:.3f} s (sim)")
                time.sleep(0.01)
            msgs = recorder.wait_count(1, "/joint_states")
        finally:
            recorder.close()
        self.assertGreaterEqual(t1 - t0, window_s * 0.95, "/clock did not advance by the sim-time sleep")
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        self.assertTrue(np.all(np.diff(stamps) > 0), "stamps not strictly increasing")
        in_window = int(np.count_nonzero((stamps > t0) & (stamps <= t1)))
        expected = (t1 - t0) * rate_hz
        self.assertLessEqual(abs(in_window - expected), tolerance * expected + 1,
                             f"{in_window} /joint_states in {t1 - t0:.3f} s of sim time; {rate_hz} Hz gives "
                             f"{expected:.1f}")

    def test_gazebo_clients_work_unchanged(self):
        """A plain gazebo_msgs client: GetModelState returns the pose of a world model; the URDF text of a model
        spawns it (static by its <gazebo><static> block); GetWorldProperties lists it."""
        get = rospy.ServiceProxy("/gazebo/get_model_state", GetModelState)
        res = get("table", "world")
        self.assertTrue(res.success, res.status_message)
        world = rovi_models.load_world()
        table = next(m for m in world.models if m.name == "table")
        np.testing.assert_allclose(tf.from_pose_msg(res.pose), table.world_T_model, atol=1e-6)
        self.assertEqual(res.header.frame_id, "world")
        urdf = open(rovi_models.model_urdf("mug"), encoding="utf-8").read()
        urdf = urdf.replace("</robot>", "<gazebo><static>true</static></gazebo></robot>")
        T = tf.make_transform((0.9, 1.2, 0.76))
        spawn = rospy.ServiceProxy("/gazebo/spawn_urdf_model", SpawnModel)
        res = spawn("mug9", urdf, "", tf.to_pose_msg(T), "world")
        self.assertTrue(res.success, res.status_message)
        try:
            self.assertIn("mug9", rospy.ServiceProxy("/gazebo/get_world_properties", GetWorldProperties)().model_names)
            rospy.sleep(0.5)                                   # sim time: a static model does not fall
            np.testing.assert_allclose(self.sim.get_pose("mug9"), T, atol=1e-6)
        finally:
            self.sim.delete("mug9")

    def test_services_round_trip_and_fail_cleanly(self):
        T = tf.make_transform((0.3, 1.0, 0.76), rpy=(0.0, 0.0, 0.3))
        self.sim.pause()                                     # so nothing falls between the calls
        self.sim.spawn("milk1", "milk", T)
        np.testing.assert_allclose(self.sim.get_pose("milk1"), T, atol=1e-9)
        T2 = tf.make_transform((0.5, 1.0, 0.8))
        self.sim.set_pose("milk1", T2)
        np.testing.assert_allclose(self.sim.get_pose("milk1"), T2, atol=1e-9)
        t0 = self.sim.step(0)
        self.assertAlmostEqual(self.sim.step(10) - t0, 0.010, places=9)
        self.sim.unpause()
        self.assertIn("milk1", self.sim.model_names())
        self.assertEqual(self.sim.get_pose("ur5::link0")[:3, 3].round(6).tolist(), [0.4, 0.55, 0.74])
        self.sim.delete("milk1")
        self.assertNotIn("milk1", self.sim.model_names())
        for bad in (lambda: self.sim.delete("milk1"), lambda: self.sim.get_pose("nobody"),
                    lambda: self.sim.spawn("m", "no_such_model", T), lambda: self.sim.get_pose("ur5::nolink"),
                    lambda: self.sim.step(5)):                  # not paused
            with self.assertRaises(SimClientError) as e:
                bad()
            self.assertTrue(str(e.exception))
        spawn = rospy.ServiceProxy("/gazebo/spawn_sdf_model", SpawnModel)
        for xml, pose in (("milk", Pose(position=Point(math.nan, 0, 0), orientation=Quaternion(0, 0, 0, 1))),
                          ("milk", Pose(position=Point(0.3, 1.0, 0.8), orientation=Quaternion(0, 0, 0, 2.0))),
                          ("<robot", Pose(position=Point(0.3, 1.0, 0.8), orientation=Quaternion(0, 0, 0, 1))),
                          ("", Pose(position=Point(0.3, 1.0, 0.8), orientation=Quaternion(0, 0, 0, 1)))):
            res = spawn("milk2", xml, "", pose, "")
            self.assertFalse(res.success)
            self.assertTrue(res.status_message)
        self.assertNotIn("milk2", self.sim.model_names())

    def test_robot_contacts_are_published(self):
        """A static carton spawned at the upper arm's frame (reference_frame ur5::link2) touches it: ~contacts names
        the robot link and the carton, with penetration depths."""
        recorder = _Recorder("/bullet_sim/contacts", ContactsState)
        xml = '<robot name="milk"><gazebo><static>true</static></gazebo></robot>'
        spawn = rospy.ServiceProxy("/gazebo/spawn_urdf_model", SpawnModel)
        res = spawn("milk8", xml, "", Pose(orientation=Quaternion(0, 0, 0, 1)), "ur5::link2")
        self.assertTrue(res.success, res.status_message)

        def seen():
            return [s for m in list(recorder.msgs) for s in m.states if s.collision2_name.startswith("milk8::")]
        try:
            end = time.monotonic() + WALL_TIMEOUT_S
            while not seen():
                self.assertLess(time.monotonic(), end, "no contact with milk8 on /bullet_sim/contacts")
                time.sleep(0.02)
        finally:
            self.sim.delete("milk8")
            recorder.close()
        state = seen()[0]
        self.assertTrue(state.collision1_name.startswith("ur5::"), state.collision1_name)
        self.assertEqual(state.collision2_name, "milk8::milk_link::collision")
        self.assertTrue(state.depths and all(d >= 0 for d in state.depths))
        self.assertEqual(len(state.contact_positions), len(state.depths))

    def test_sensors_publish_lazily_and_carry_the_set_noise(self):
        """A new subscriber gets camera frames without any service call; ~set_sensor_noise's seed reproduces the
        camera noise exactly; its sigma sets the noise's size."""
        recorder = _Recorder("/camera/image_raw", Image)
        try:
            recorder.wait_count(1, "/camera/image_raw without a capture call")
            noise = rospy.ServiceProxy("/bullet_sim/set_sensor_noise", rs.SetSensorNoise)
            capture = rospy.ServiceProxy("/bullet_sim/capture", rs.Capture)
            self.sim.pause()                                # the same scene for every frame
            try:
                recorder.wait_quiet()                       # the frames rendered before the pause are in
                frames = []
                for sigma in (20.0, 20.0, 0.0):
                    res = noise(kinect_depth_sigma_m=0.001, camera_intensity_sigma=sigma, seed=7)
                    self.assertTrue(res.success, res.status_message)
                    n = recorder.count()
                    self.assertTrue(capture("camera").success)
                    frames.append(image_to_array(recorder.wait_count(n + 1, "/camera/image_raw")[n]))
                self.assertFalse(noise(kinect_depth_sigma_m=-1.0, camera_intensity_sigma=0.0, seed=0).success)
            finally:
                self.sim.unpause()
        finally:
            recorder.close()
        np.testing.assert_array_equal(frames[0], frames[1])
        diff = frames[0].astype(float) - frames[2]
        self.assertGreater(diff.std(), 5.0)                  # 20 levels, less the clipping at 0 and 255
        self.assertLess(diff.std(), 25.0)

    def test_release_contact_switches(self):
        release = rospy.ServiceProxy("/bullet_sim/set_release_contact", SetBool)
        for data in (True, False):
            res = release(data)
            self.assertTrue(res.success, res.message)

    def test_arm_trajectory_action_and_gripper(self):
        ur5 = Ur5(ur5_description.ARM_JOINT_NAMES, "/" + ARM_CONTROLLER)
        wsg = Wsg50(wsg50.FINGER_JOINT_NAMES, wsg50.jaw_gap_m, "/" + GRIPPER_CONTROLLER)
        traj = JointTrajectory(joint_names=list(ur5_description.ARM_JOINT_NAMES))
        q1 = list(np.add(HOME, [0.1, -0.1, 0.1, 0.0, 0.0, 0.2]))
        traj.points = [JointTrajectoryPoint(positions=q1, velocities=[0.0] * 6, time_from_start=rospy.Duration(1.0))]
        self.assertEqual(ur5.command_traj(traj).error_code, 0)
        np.testing.assert_allclose(ur5.q(), q1, atol=0.01)
        traj.joint_names[0] = "jointX"
        self.assertEqual(ur5.command_traj(traj).error_code, -2)      # INVALID_JOINTS
        ur5.command_setpoint(HOME, block=True)
        wsg.release(block=True)
        open_m = wsg.width()
        wsg.grasp(block=True)
        self.assertGreater(open_m, 0.09)
        self.assertLess(wsg.width(), 0.01)

    def test_controller_manager_lists_the_simulators_controllers(self):
        from controller_manager_msgs.srv import ListControllers
        rospy.wait_for_service("/controller_manager/list_controllers", WALL_TIMEOUT_S)
        listed = rospy.ServiceProxy("/controller_manager/list_controllers", ListControllers)().controller
        states = {c.name: (c.type, c.state) for c in listed}
        self.assertEqual(states[ARM_CONTROLLER], ("ur5_controllers/JointPositionController", "running"))
        self.assertEqual(states[GRIPPER_CONTROLLER], ("wsg50/JointEffortController", "running"))

    def test_model_states_in_gazebo_form(self):
        msg = rospy.wait_for_message("/gazebo/model_states", ModelStates, timeout=WALL_TIMEOUT_S)
        self.assertIn("ur5", msg.name)
        self.assertEqual(len(msg.name), len(msg.pose))
        self.assertEqual(len(msg.name), len(msg.twist))


if __name__ == "__main__":
    rostest.rosrun("bullet_sim", "check_workcell", CheckWorkcell, sys.argv)

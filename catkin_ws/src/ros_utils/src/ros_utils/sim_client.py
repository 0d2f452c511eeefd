"""Python client of the bullet_sim node: the original's ``gazebo.h``, ``ur5.h`` and ``wsg50.h`` (needs rospy).

    sim = Sim()                        # gazebo_msgs services under /gazebo, the sim-only ones under /bullet_sim
    world_T_milk = sim.get_pose("milk1")
    sim.set_pose("milk1", world_T_milk @ tf.translation(0.01))
    img = sim.camera().get_img()       # (480, 640, 3) uint8, freshly rendered
    cloud = sim.kinect().get_cloud()   # (N, 3) in kinect_optical_frame
    Ur5(ur5_description.ARM_JOINT_NAMES, "/" + bullet_sim.ARM_CONTROLLER).command_setpoint(q, block=True)
    Wsg50(wsg50.FINGER_JOINT_NAMES, wsg50.jaw_gap_m, "/" + bullet_sim.GRIPPER_CONTROLLER).grasp(block=True)

Poses are 4x4 ``world_T_model`` numpy arrays. Failures raise :class:`SimClientError` with the node's message.
The robot's joint names (and the jaw-gap rule) are constructor arguments: ros_utils sits below the robot's
metadata packages (wsg50 uses ros_utils), so the caller passes them from ur5_description / wsg50.
"""
import threading
import time

import numpy as np
import rospy
from sensor_msgs.msg import Image, JointState, PointCloud2
from std_msgs.msg import Float64
from std_srvs.srv import Empty

import gazebo_msgs.msg as gm
import gazebo_msgs.srv as gs
import rovi_msgs.srv as rs

from . import transforms as tf


# 1 s of /joint_states at 100 Hz (the publisher's queue too): see _Latest
JOINT_STATES_QUEUE_SIZE = 100


class SimClientError(RuntimeError):
    """A simulator service or action failed; the message is the node's status message."""


class _Latest:
    """Keeps the latest message of a topic and lets callers wait for one newer than a stamp.

    rospy shares one connection per topic among a process's subscribers, with the queue size (and tcp_nodelay) of
    the first: a small-message topic (/joint_states) gets a deep queue so that another subscriber of the same
    process that needs every message (an evaluation, a recorder) never loses one; big sensor frames keep 1.
    """

    def __init__(self, topic, msg_class, queue_size=1, tcp_nodelay=False):
        self._cond = threading.Condition()
        self._msg = None
        self._sub = rospy.Subscriber(topic, msg_class, self._cb, queue_size=queue_size, buff_size=2 ** 24,
                                     tcp_nodelay=tcp_nodelay)
        self.topic = topic

    def _cb(self, msg):
        with self._cond:
            self._msg = msg
            self._cond.notify_all()

    def wait(self, newer_than=None, timeout_s=10.0):
        end = time.monotonic() + timeout_s
        with self._cond:
            while (self._msg is None or (newer_than is not None and hasattr(self._msg, "header")
                                         and self._msg.header.stamp < newer_than)):
                left = end - time.monotonic()
                if left <= 0 or rospy.is_shutdown():
                    raise SimClientError(f"no message on {self.topic} within {timeout_s} s")
                self._cond.wait(min(left, 0.1))
            return self._msg

    def close(self):
        self._sub.unregister()


def image_to_array(msg):
    """sensor_msgs/Image (rgb8, bgr8, mono8 or 32FC1) -> numpy (H, W, 3) uint8 RGB, (H, W) uint8 or float32."""
    if msg.encoding in ("rgb8", "bgr8"):
        a = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, :msg.width * 3]
        a = a.reshape(msg.height, msg.width, 3)
        return a[..., ::-1].copy() if msg.encoding == "bgr8" else a.copy()
    if msg.encoding == "mono8":
        return np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, :msg.width].copy()
    if msg.encoding == "32FC1":
        dt = np.dtype("<f4") if not msg.is_bigendian else np.dtype(">f4")
        return np.frombuffer(msg.data, dt).reshape(msg.height, msg.step // 4)[:, :msg.width].astype(np.float32)
    raise SimClientError(f"unsupported image encoding '{msg.encoding}'")


def cloud_to_array(msg, keep_nan=False):
    """sensor_msgs/PointCloud2 with float32 x, y, z -> (N, 3) float64 (finite points unless keep_nan)."""
    offsets = {f.name: f.offset for f in msg.fields}
    if not {"x", "y", "z"} <= set(offsets):
        raise SimClientError(f"point cloud has no x, y, z fields ({sorted(offsets)})")
    dt = np.dtype({"names": ["x", "y", "z"], "formats": ["<f4"] * 3 if not msg.is_bigendian else [">f4"] * 3,
                   "offsets": [offsets["x"], offsets["y"], offsets["z"]], "itemsize": msg.point_step})
    rec = np.frombuffer(msg.data, dt, count=msg.width * msg.height)
    pts = np.stack([rec["x"], rec["y"], rec["z"]], axis=1).astype(np.float64)
    return pts if keep_nan else pts[np.all(np.isfinite(pts), axis=1)]


class Sensor:
    """One sensor: ``get_img()`` / ``get_depth()`` / ``get_cloud()`` render a fresh frame via the capture service."""

    def __init__(self, sim, name, topics):
        self._sim, self.name = sim, name
        self._topics = topics
        self._subs = {}
        self.frame_id = ""

    def _fresh(self, key, msg_class, timeout_s):
        if key not in self._subs:
            self._subs[key] = _Latest(self._topics[key], msg_class)
        sub = self._subs[key]
        end = time.monotonic() + timeout_s
        while True:
            # the publisher may not know the new subscriber yet: capture until a frame arrives
            stamp = self._sim.capture(self.name)
            try:
                msg = sub.wait(newer_than=stamp, timeout_s=min(1.0, max(0.05, end - time.monotonic())))
                self.frame_id = msg.header.frame_id
                return msg
            except SimClientError:
                if time.monotonic() > end:
                    raise

    def get_img(self, timeout_s=10.0):
        return image_to_array(self._fresh("image", Image, timeout_s))

    def get_depth(self, timeout_s=10.0):
        return image_to_array(self._fresh("depth", Image, timeout_s))

    def get_cloud(self, timeout_s=10.0, keep_nan=False):
        """(N, 3) points [m] in the sensor's optical frame (``self.frame_id``)."""
        return cloud_to_array(self._fresh("points", PointCloud2, timeout_s), keep_nan)


class Sim:
    """The simulator's services: the gazebo_msgs ones under ``gazebo_ns`` (as a Gazebo client calls them), the
    sim-only ones (step, capture) under ``ns`` (the bullet_sim node's name)."""

    def __init__(self, ns="/bullet_sim", gazebo_ns="/gazebo", timeout_s=10.0):
        self.ns = ns.rstrip("/")
        self.gazebo_ns = gazebo_ns.rstrip("/")
        self.timeout_s = timeout_s
        self._proxies = {}
        self._sensors = {}

    def _call(self, name, srv_class, *args, check=True, ns=None):
        full = f"{self.gazebo_ns if ns is None else ns}/{name}"
        if full not in self._proxies:
            try:
                rospy.wait_for_service(full, timeout=self.timeout_s)
            except rospy.ROSException as e:
                raise SimClientError(f"service {full} not available within {self.timeout_s} s") from e
            self._proxies[full] = rospy.ServiceProxy(full, srv_class, persistent=False)
        res = self._proxies[full](*args)
        if check and hasattr(res, "success") and not res.success:
            raise SimClientError(f"{full}: {res.status_message}")
        return res

    def _extra(self, name, srv_class, *args):
        return self._call(name, srv_class, *args, ns=self.ns)

    def get_pose(self, name, reference_frame=""):
        """world_T_model of a model, or world_T_link for 'model::link'."""
        if "::" in name:
            res = self._call("get_link_state", gs.GetLinkState, name, reference_frame)
            return tf.from_pose_msg(res.link_state.pose)
        return tf.from_pose_msg(self._call("get_model_state", gs.GetModelState, name, reference_frame).pose)

    def set_pose(self, name, world_T_model):
        state = gm.ModelState(model_name=name, pose=tf.to_pose_msg(world_T_model), reference_frame="world")
        self._call("set_model_state", gs.SetModelState, state)

    def spawn(self, name, model, world_T_model, static=None):
        """Spawn model type ``model`` (a model in models/) as ``name``; ``static`` True fixes it (None: the
        model's URDF decides). The simulator takes the model type from the URDF's robot name."""
        xml = model if static is None else (f'<robot name="{model}"><gazebo><static>{str(bool(static)).lower()}'
                                            f'</static></gazebo></robot>')
        self._call("spawn_urdf_model", gs.SpawnModel, name, xml, "", tf.to_pose_msg(world_T_model), "world")

    def delete(self, name):
        self._call("delete_model", gs.DeleteModel, name)

    def model_names(self):
        return list(self._call("get_world_properties", gs.GetWorldProperties).model_names)

    def pause(self):
        self._call("pause_physics", Empty)

    def unpause(self):
        self._call("unpause_physics", Empty)

    def step(self, steps=1):
        """Advance a paused simulation; returns the sim time [s]."""
        return self._extra("step", rs.Step, int(steps)).sim_time

    def reset_world(self):
        self._call("reset_world", Empty)

    def capture(self, sensor):
        """Render ``sensor`` now; returns the stamp of the published frame."""
        return self._extra("capture", rs.Capture, sensor).header.stamp

    def _sensor(self, name, topics):
        if name not in self._sensors:
            self._sensors[name] = Sensor(self, name, topics)
        return self._sensors[name]

    def camera(self):
        return self._sensor("camera", {"image": "/camera/image_raw"})

    def kinect(self):
        return self._sensor("kinect", {"image": "/kinect/color/image_raw", "depth": "/kinect/depth/image_raw",
                                       "points": "/kinect/depth/points"})


class _JointStates:
    def __init__(self):
        self._latest = _Latest("/joint_states", JointState, queue_size=JOINT_STATES_QUEUE_SIZE, tcp_nodelay=True)

    def positions(self, names, timeout_s=5.0):
        msg = self._latest.wait(timeout_s=timeout_s)
        try:
            return np.array([msg.position[msg.name.index(n)] for n in names])
        except ValueError as e:
            raise SimClientError(f"/joint_states lacks a joint of {list(names)}") from e


def _joint_names(names, what):
    names = tuple(str(name) for name in names)
    if not names or len(set(names)) != len(names):
        raise ValueError(f"{what}: joint_names must be distinct and not empty, got {list(names)}")
    return names


class Ur5:
    """The arm: set-points on <controller>/command (a one-point trajectory_msgs/JointTrajectory at once, as
    joint_trajectory_controller takes it) and trajectories through its action.

    joint_names: the arm's joints in command order (ur5_description.ARM_JOINT_NAMES); controller: the arm
    controller's namespace ("/" + bullet_sim.ARM_CONTROLLER for the simulator).
    """

    def __init__(self, joint_names, controller):
        from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
        self.joint_names = _joint_names(joint_names, "Ur5")
        self._msg_cls, self._point_cls = JointTrajectory, JointTrajectoryPoint
        self._controller = controller
        self._pub = rospy.Publisher(f"{controller}/command", JointTrajectory, queue_size=1, latch=True)
        self._states = _JointStates()
        self._action = None

    def q(self):
        """The current arm joint positions [rad] from /joint_states."""
        return self._states.positions(self.joint_names)

    def command_setpoint(self, q, block=False, tolerance_rad=1e-3, timeout_s=10.0):
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (len(self.joint_names),) or not np.all(np.isfinite(q)):
            raise ValueError(f"command_setpoint: need {len(self.joint_names)} finite joint positions, "
                             f"got {q.tolist()}")
        self._pub.publish(self._msg_cls(joint_names=list(self.joint_names),
                                        points=[self._point_cls(positions=q.tolist())]))
        if block:
            start = rospy.Time.now()
            while np.max(np.abs(self.q() - q)) > tolerance_rad:
                if (rospy.Time.now() - start).to_sec() > timeout_s or rospy.is_shutdown():
                    raise SimClientError(f"arm did not reach {q.tolist()} within {timeout_s} s (sim time)")
                rospy.sleep(0.01)

    def command_traj(self, trajectory, wait=True, timeout_s=60.0):
        """Execute a trajectory_msgs/JointTrajectory through the action; returns the result (error_code 0 = ok)."""
        import actionlib
        from control_msgs.msg import FollowJointTrajectoryAction, FollowJointTrajectoryGoal
        if self._action is None:
            self._action = actionlib.SimpleActionClient(f"{self._controller}/follow_joint_trajectory",
                                                        FollowJointTrajectoryAction)
            if not self._action.wait_for_server(rospy.Duration(timeout_s)):
                raise SimClientError(f"{self._controller}/follow_joint_trajectory is not available")
        self._action.send_goal(FollowJointTrajectoryGoal(trajectory=trajectory))
        if not wait:
            return None
        if not self._action.wait_for_result(rospy.Duration(timeout_s)):
            self._action.cancel_goal()
            raise SimClientError(f"trajectory not finished within {timeout_s} s")
        return self._action.get_result()


class Wsg50:
    """The gripper: effort on <controller>/command (negative closes).

    joint_names: the two finger joints (wsg50.FINGER_JOINT_NAMES); jaw_gap_m: (q_r_m, q_l_m) -> the gap between the
    pads, m (wsg50.jaw_gap_m); controller: its namespace ("/" + bullet_sim.GRIPPER_CONTROLLER for the simulator).
    """

    GRASP_EFFORT_N = -10.0
    RELEASE_EFFORT_N = 10.0
    SETTLE_S = 2.0

    def __init__(self, joint_names, jaw_gap_m, controller):
        self.joint_names = _joint_names(joint_names, "Wsg50")
        if len(self.joint_names) != 2 or not callable(jaw_gap_m):
            raise ValueError(f"Wsg50: need two finger joint names and a callable jaw_gap_m, got "
                             f"{list(self.joint_names)} and {jaw_gap_m!r}")
        self._jaw_gap_m = jaw_gap_m
        self._pub = rospy.Publisher(f"{controller}/command", Float64, queue_size=1, latch=True)
        self._states = _JointStates()

    def command(self, effort_n, block=False):
        self._pub.publish(Float64(float(effort_n)))
        if block:
            rospy.sleep(self.SETTLE_S)       # sim time: the effort ramp (0.4 s) plus the jaws' travel

    def grasp(self, block=False):
        self.command(self.GRASP_EFFORT_N, block)

    def release(self, block=False):
        self.command(self.RELEASE_EFFORT_N, block)

    def width(self):
        """The jaw gap [m]: jaw_gap_m of the finger joints' positions."""
        q_r, q_l = self._states.positions(self.joint_names)
        return float(self._jaw_gap_m(q_r, q_l))

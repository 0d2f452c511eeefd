"""The ROS workcell backend: the pipeline's ``Workcell`` over topics, actions, services and tf only.

It drives the simulator node exactly as it would drive a real cell (the names come from a profile,
``config/sim_cell.yaml`` or ``config/real_cell.yaml``):

- arm: control_msgs/FollowJointTrajectory (``arm_action``), /joint_states, the controller's state topic for the
  tracking error;
- gripper: control_msgs/GripperCommand (``gripper_action``), the jaw gap from the finger joints in /joint_states;
- sensors: the Kinect PointCloud2 and the top camera image, in the frames tf gives (fresh frames: stamped after the
  request);
- scene: gazebo_msgs services (``gazebo_namespace``) only to set up a trial and, labelled EVALUATION ONLY, to read
  the ground truth; the pipeline's decisions never read them. The simulator's own extras (``sim_namespace``: the
  sensor noise of a trial, the release contact settings, the contact monitor) are used when present; a real cell
  has none ("" turns them off).

Time is the workcell's /clock: the simulator keeps stepping while the pipeline thinks, as the world would.
Imports rospy (a ROS node's module); never pybullet or bullet_sim.
"""
from __future__ import annotations

import dataclasses
import threading
import time
from typing import Dict, List, Optional, Tuple

import numpy as np
import rospy

import wsg50
import ur5_description
from ros_utils import transforms as tf
from ros_utils.static_tf import transform_listener

from .ros_io import LatestMessage, RosWorkcellError, service_proxy, wait_sim, wait_until
from .scene import SceneSetup
from .workcell import Contact, ExecutionResult, JointTrajectorySamples, Workcell


@dataclasses.dataclass
class RosWorkcellConfig:
    """The names of a cell (a profile YAML) and the backend's waits. Waits are sim time unless they say wall."""
    arm_action: str = "/ur5_joint_position_controller/follow_joint_trajectory"
    arm_state_topic: str = "/ur5_joint_position_controller/state"
    arm_joint_names: List[str] = dataclasses.field(default_factory=lambda: list(ur5_description.ARM_JOINT_NAMES))
    gripper_action: str = "/wsg50_joint_effort_controller/gripper_cmd"
    gripper_services_ns: str = "/wsg_50_driver"        # the WSG50 driver's move/grasp/release (not used here)
    finger_joint_names: List[str] = dataclasses.field(default_factory=lambda: list(wsg50.FINGER_JOINT_NAMES))
    joint_states_topic: str = "/joint_states"
    cloud_topic: str = "/kinect/depth/points"
    image_topic: str = "/camera/image_raw"
    camera_info_topic: str = "/camera/camera_info"
    world_frame: str = "world"
    base_frame: str = ur5_description.BASE_LINK
    static_tf_only: bool = True                        # the base and sensor frames are fixed: /tf_static alone
    gazebo_namespace: str = "/gazebo"                  # "" = no model services (a real cell: reset is manual)
    sim_namespace: str = "/bullet_sim"                 # "" = no simulator extras
    contacts_topic: str = "/bullet_sim/contacts"       # gazebo_msgs/ContactsState; "" = not monitored
    gripper_open_gap_m: float = wsg50.MIN_GAP_M + 2.0 * wsg50.STROKE_M
    gripper_open_effort_n: float = 10.0                # the reset opens the jaws with this force
    robot_model: str = "ur5"                           # the robot's model name in the contact messages
    reset_settle_s: float = 0.3
    execute_timeout_margin_s: float = 5.0
    contact_flush_s: float = 0.02                      # after a result, for the last contact messages
    timeout_wall_s: float = 60.0                       # any single wait: the workcell is dead beyond this

    def validate(self):
        if len(self.arm_joint_names) != 6 or len(set(self.arm_joint_names)) != 6:
            raise ValueError(f"arm_joint_names: need 6 distinct names, got {self.arm_joint_names}")
        if len(self.finger_joint_names) != 2:
            raise ValueError(f"finger_joint_names: need 2 names, got {self.finger_joint_names}")
        for name in ("reset_settle_s", "execute_timeout_margin_s", "contact_flush_s"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0")
        if self.timeout_wall_s <= 0:
            raise ValueError("timeout_wall_s must be > 0")


def load_profile(path) -> RosWorkcellConfig:
    """A RosWorkcellConfig from a profile YAML (unknown keys and wrong types raise ConfigError naming them)."""
    from ros_utils.params import load_yaml_config
    return load_yaml_config(RosWorkcellConfig, path)


class RosWorkcell(Workcell):
    """The Workcell of a running ROS graph (call after ``rospy.init_node`` with use_sim_time)."""

    def __init__(self, config: Optional[RosWorkcellConfig] = None):
        import actionlib
        import tf2_ros
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction, JointTrajectoryControllerState
        from sensor_msgs.msg import Image, JointState, PointCloud2

        self.config = c = config or RosWorkcellConfig()
        c.validate()
        wall = c.timeout_wall_s
        self._tf = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self._tf_listener = transform_listener(self._tf, c.static_tf_only)
        self._joint_states = LatestMessage(c.joint_states_topic, JointState, raw=True)
        self._cloud = LatestMessage(c.cloud_topic, PointCloud2, lazy=True)
        self._image = LatestMessage(c.image_topic, Image, lazy=True, buff_size=2 ** 22)
        self._arm = actionlib.SimpleActionClient(c.arm_action, FollowJointTrajectoryAction)
        self._gripper = actionlib.SimpleActionClient(c.gripper_action, GripperCommandAction)
        for client, name in ((self._arm, c.arm_action), (self._gripper, c.gripper_action)):
            if not client.wait_for_server(rospy.Duration(wall)):
                raise RosWorkcellError(f"action server {name} is not available within {wall:.0f} s")
        self._joint_states.wait_newer(timeout_wall_s=wall)
        self._tracking_lock = threading.Lock()
        self._tracking: Optional[List[float]] = None      # max |error| per state message while executing
        # raw (rospy.AnyMsg): decoded only while an execution watches them (see LatestMessage)
        self._state_class, self._contacts_class = JointTrajectoryControllerState, None
        self._watching = False
        self._state_sub = rospy.Subscriber(c.arm_state_topic, rospy.AnyMsg, self._on_state,
                                           queue_size=100, tcp_nodelay=True) if c.arm_state_topic else None
        self._contacts_lock = threading.Lock()
        self._contacts: List[Tuple[float, str, str, float]] = []    # (t_s, robot link, model, depth_m)
        self._contact_sub = None
        if c.contacts_topic:
            from gazebo_msgs.msg import ContactsState
            self._contacts_class = ContactsState
            self._contact_sub = rospy.Subscriber(c.contacts_topic, rospy.AnyMsg, self._on_contacts,
                                                 queue_size=1000, tcp_nodelay=True)
        self._services: Dict[str, object] = {}
        self._scene_models: Dict[str, str] = {}           # name -> model type of what this backend spawned
        self._robot_name = c.robot_model
        self._world_T_base: Optional[np.ndarray] = None
        self._counters = {"execute_wall_s": 0.0, "capture_wall_s": 0.0, "reset_wall_s": 0.0}

    # --- plumbing ------------------------------------------------------------------------------------------------
    def _service(self, name: str, srv_class):
        if name not in self._services:
            self._services[name] = service_proxy(name, srv_class, self.config.timeout_wall_s)
        return self._services[name]

    def _gazebo(self, name: str, srv_class):
        if not self.config.gazebo_namespace:
            raise RosWorkcellError(f"no model services configured (gazebo_namespace is empty): cannot {name}")
        return self._service(f"{self.config.gazebo_namespace.rstrip('/')}/{name}", srv_class)

    def _sim(self, name: str, srv_class):
        """A simulator extra, or None on a cell that has none."""
        if not self.config.sim_namespace:
            return None
        return self._service(f"{self.config.sim_namespace.rstrip('/')}/{name}", srv_class)

    def _on_state(self, raw) -> None:
        if self._tracking is None:
            return
        msg = self._state_class().deserialize(raw._buff)
        with self._tracking_lock:
            if self._tracking is not None and msg.error.positions:
                self._tracking.append(float(np.max(np.abs(msg.error.positions))))

    def _on_contacts(self, raw) -> None:
        if not self._watching:
            return
        msg = self._contacts_class().deserialize(raw._buff)
        t_s = msg.header.stamp.to_sec()
        rows = []
        for state in msg.states:
            a, b = _model_link(state.collision1_name), _model_link(state.collision2_name)
            if b[0] == self._robot_name:
                a, b = b, a
            if a[0] != self._robot_name:
                continue
            depth = max(state.depths) if state.depths else 0.0
            rows.append((t_s, a[1], b[0], float(depth)))
        with self._contacts_lock:
            self._contacts.extend(rows)

    def _transform(self, target: str, source: str, stamp: rospy.Time) -> np.ndarray:
        try:
            ts = self._tf.lookup_transform(target, source, stamp, rospy.Duration(self.config.timeout_wall_s))
        except Exception as error:     # tf2's lookup, connectivity and extrapolation errors
            raise RosWorkcellError(f"no transform {target} <- {source} at {stamp.to_sec():.3f} s: {error}") from error
        return tf.from_transform_msg(ts.transform)

    # --- scene ---------------------------------------------------------------------------------------------------
    def reset(self, scene: SceneSetup) -> None:
        from gazebo_msgs.srv import DeleteModel, GetWorldProperties, SpawnModel
        from std_srvs.srv import Empty

        c, t0 = self.config, time.perf_counter()
        free = scene.free_objects()                 # the object first, then the others on the pad (issue 16)
        wanted = {o.name: o.model for o in scene.obstacles + free}
        present = set(self._gazebo("get_world_properties", GetWorldProperties)().model_names)
        for name in list(self._scene_models):
            if wanted.get(name) != self._scene_models[name] or name not in present:
                if name in present:
                    self._check(self._gazebo("delete_model", DeleteModel)(name), f"delete_model {name}")
                del self._scene_models[name]
        self._gazebo("reset_world", Empty)()         # robot home, controllers restarted, models at their spawn poses
        static = {o.name for o in scene.obstacles}
        spawn = self._gazebo("spawn_urdf_model", SpawnModel)
        for name, model, world_T in [(o.name, o.model, o.world_T_model) for o in scene.obstacles + free]:
            if name in present and name not in self._scene_models:
                # left by another client (an earlier orchestrator, the world file): replaced, so that its type
                # and its static flag are the scene's
                rospy.logwarn("reset: replacing the workcell's model '%s' with the scene's %s", name, model)
                self._check(self._gazebo("delete_model", DeleteModel)(name), f"delete_model {name}")
            if name not in self._scene_models:
                self._check(spawn(name, _model_xml(model, name in static), "", tf.to_pose_msg(world_T), "world"),
                            f"spawn_urdf_model {name} ({model})")
                self._scene_models[name] = model
            else:
                self._set_pose(name, world_T)
        self._configure_sensors(scene)
        self.set_release_contact(True)              # the gripper opens; the next grasp sets the holding contacts
        self.set_gripper_effort(c.gripper_open_effort_n, 0.0)
        wait_sim(c.reset_settle_s, c.timeout_wall_s)
        self._counters["reset_wall_s"] += time.perf_counter() - t0

    def _set_pose(self, name: str, world_T_model: np.ndarray) -> None:
        from gazebo_msgs.msg import ModelState
        from gazebo_msgs.srv import SetModelState
        state = ModelState(model_name=name, pose=tf.to_pose_msg(world_T_model), reference_frame="world")
        self._check(self._gazebo("set_model_state", SetModelState)(state), f"set_model_state {name}")

    def _configure_sensors(self, scene: SceneSetup) -> None:
        from rovi_msgs.srv import SetSensorNoise
        proxy = self._sim("set_sensor_noise", SetSensorNoise)
        if proxy is not None:
            self._check(proxy(kinect_depth_sigma_m=scene.kinect_depth_sigma_m,
                              camera_intensity_sigma=scene.camera_intensity_sigma, seed=int(scene.noise_seed),
                              kinect_dropout_ratio=scene.kinect_dropout_ratio,
                              kinect_edge_sigma_m=scene.kinect_edge_sigma_m),
                        "set_sensor_noise")

    @staticmethod
    def _check(response, what: str):
        if hasattr(response, "success") and not response.success:
            raise RosWorkcellError(f"{what}: {response.status_message}")
        return response

    # --- sensors -------------------------------------------------------------------------------------------------
    def kinect_cloud_world(self) -> np.ndarray:
        from ros_utils.sim_client import cloud_to_array
        t0 = time.perf_counter()
        msg = self._cloud.wait_newer(rospy.Time.now(), self.config.timeout_wall_s)
        points = cloud_to_array(msg)
        world_T_cloud = self._transform(self.config.world_frame, msg.header.frame_id, msg.header.stamp)
        self._counters["capture_wall_s"] += time.perf_counter() - t0
        return (points @ world_T_cloud[:3, :3].T + world_T_cloud[:3, 3]).astype(np.float32)

    def camera_image(self) -> np.ndarray:
        from ros_utils.sim_client import image_to_array
        t0 = time.perf_counter()
        image = image_to_array(self._image.wait_newer(rospy.Time.now(), self.config.timeout_wall_s))
        self._counters["capture_wall_s"] += time.perf_counter() - t0
        return image

    # --- robot ---------------------------------------------------------------------------------------------------
    def _joints(self, names) -> np.ndarray:
        msg = self._joint_states.latest
        try:
            return np.array([msg.position[msg.name.index(n)] for n in names], dtype=float)
        except ValueError as error:
            raise RosWorkcellError(f"{self.config.joint_states_topic} lacks a joint of {list(names)} "
                                   f"(it has {list(msg.name)})") from error

    def joint_positions(self) -> np.ndarray:
        return self._joints(self.config.arm_joint_names)

    def world_T_base(self) -> np.ndarray:
        if self._world_T_base is None:
            self._world_T_base = self._transform(self.config.world_frame, self.config.base_frame, rospy.Time(0))
        return self._world_T_base.copy()

    def execute(self, trajectory: JointTrajectorySamples, watch_models: Tuple[str, ...] = (),
                goal_tolerance_rad: Optional[float] = None) -> ExecutionResult:
        from control_msgs.msg import FollowJointTrajectoryGoal, JointTolerance
        trajectory.validate()
        c = self.config
        goal = FollowJointTrajectoryGoal(trajectory=_trajectory_msg(trajectory, c.arm_joint_names))
        if goal_tolerance_rad is not None:
            goal.goal_tolerance = [JointTolerance(name=n, position=float(goal_tolerance_rad))
                                   for n in c.arm_joint_names]
        done = threading.Event()
        t_wall0 = time.perf_counter()
        with self._tracking_lock:
            self._tracking = []
        with self._contacts_lock:
            self._contacts, self._watching = [], True
        t_start = rospy.get_time()
        self._arm.send_goal(goal, done_cb=lambda *_: done.set())
        deadline_sim = t_start + trajectory.duration_s + c.execute_timeout_margin_s
        try:
            wait_until(lambda: done.is_set() or rospy.get_time() > deadline_sim,
                       c.timeout_wall_s + trajectory.duration_s, f"{c.arm_action} to finish")
        except RosWorkcellError:
            self._arm.cancel_goal()
            self._tracking, self._watching = None, False
            raise
        t_end = rospy.get_time()
        if not done.is_set():
            self._arm.cancel_goal()
            ok, code, message = False, -5, f"no result within {trajectory.duration_s + c.execute_timeout_margin_s:.1f} s"
        else:
            result = self._arm.get_result()
            code = int(result.error_code) if result is not None else -1
            ok = code == 0 and self._arm.get_state() == _succeeded()
            message = (result.error_string if result is not None else "") or self._arm.get_goal_status_text()
        wait_sim(c.contact_flush_s, c.timeout_wall_s)
        with self._tracking_lock:
            errors, self._tracking = self._tracking, None
        self._watching = False
        contacts = self._contacts_between(t_start, t_end + c.contact_flush_s, set(watch_models))
        self._counters["execute_wall_s"] += time.perf_counter() - t_wall0
        return ExecutionResult(ok, code, message, t_end - t_start, max(errors) if errors else float("nan"), contacts)

    def _contacts_between(self, t0_s: float, t1_s: float, models: set) -> List[Contact]:
        with self._contacts_lock:
            rows, self._contacts = self._contacts, []
        return [Contact(link, model, t_s, depth) for t_s, link, model, depth in rows
                if t0_s <= t_s <= t1_s and model in models]

    def set_gripper_effort(self, effort_n: float, settle_s: float) -> None:
        """GripperCommand towards closed (effort < 0) or open, with at most |effort| N; settle_s of sim time."""
        from control_msgs.msg import GripperCommand, GripperCommandGoal
        position = 0.0 if effort_n < 0 else self.config.gripper_open_gap_m
        self._gripper.send_goal(GripperCommandGoal(command=GripperCommand(position=position,
                                                                          max_effort=abs(float(effort_n)))))
        if settle_s > 0:
            wait_sim(settle_s, self.config.timeout_wall_s)

    def set_release_contact(self, releasing: bool) -> None:
        from std_srvs.srv import SetBool
        proxy = self._sim("set_release_contact", SetBool)
        if proxy is not None:
            response = proxy(bool(releasing))
            if not response.success:
                raise RosWorkcellError(f"set_release_contact: {response.message}")

    def finger_width_m(self) -> float:
        return wsg50.jaw_gap_m(*self._joints(self.config.finger_joint_names))

    def wait(self, duration_s: float) -> None:
        wait_sim(duration_s, self.config.timeout_wall_s + duration_s)

    def sim_time_s(self) -> float:
        return rospy.get_time()

    def ground_truth(self, model_name: str) -> Optional[np.ndarray]:
        """EVALUATION ONLY (gazebo_msgs/GetModelState): the true world_T_model, None if not in the scene."""
        from gazebo_msgs.srv import GetModelState
        if not self.config.gazebo_namespace:
            return None
        response = self._gazebo("get_model_state", GetModelState)(model_name, "world")
        return tf.from_pose_msg(response.pose) if response.success else None

    def stats(self) -> Dict[str, float]:
        return dict(self._counters)

    def close(self) -> None:
        for sub in (self._state_sub, self._contact_sub):
            if sub is not None:
                sub.unregister()
        self._joint_states.close()
        self._cloud.close()
        self._image.close()


def _model_link(collision_name: str) -> Tuple[str, str]:
    """'model::link::collision' (Gazebo's naming) or 'model::link' -> (model, link)."""
    parts = collision_name.split("::")
    return parts[0], parts[1] if len(parts) > 1 else ""


def _model_xml(model_type: str, static: bool) -> str:
    """The URDF text of a model in models/, as a Gazebo client sends it; a static one says so the Gazebo way."""
    import rovi_models
    with open(rovi_models.model_urdf(model_type), encoding="utf-8") as handle:
        urdf = handle.read()
    if static:
        urdf = urdf.replace("</robot>", "  <gazebo><static>true</static></gazebo>\n</robot>")
    return urdf


def _succeeded() -> int:
    from actionlib_msgs.msg import GoalStatus
    return GoalStatus.SUCCEEDED


def _trajectory_msg(trajectory: JointTrajectorySamples, joint_names):
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    qdd = trajectory.qdd_rad_s2
    points = [JointTrajectoryPoint(positions=trajectory.q_rad[k].tolist(),
                                   velocities=trajectory.qd_rad_s[k].tolist(),
                                   accelerations=[] if qdd is None else qdd[k].tolist(),
                                   time_from_start=rospy.Duration.from_sec(float(trajectory.t_s[k])))
              for k in range(len(trajectory.t_s))]
    return JointTrajectory(joint_names=list(joint_names), points=points)

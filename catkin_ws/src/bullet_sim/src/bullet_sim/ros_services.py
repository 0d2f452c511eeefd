"""The simulator's services (imports rospy; used only by ``scripts/bullet_sim_node``).

- :class:`GazeboServices`: gazebo_msgs and std_srvs services under the Gazebo namespace (``~gazebo_namespace``,
  default ``/gazebo``), so that a Gazebo client script runs unchanged: get/set_model_state, spawn_sdf_model and
  spawn_urdf_model (a URDF or SDF text, or one of our model types: ``bullet_sim.model_xml``), delete_model,
  get_world_properties, get/set_link_state, get_link_properties, pause_physics, unpause_physics, reset_world; and
  the ``set_model_state`` and ``set_link_state`` topics.
- :class:`SimExtras`: what Gazebo lacks, our types, under the node's private namespace: ``~step``, ``~capture``,
  ``~set_projector``, ``~set_sensor_noise``, ``~set_release_contact``.

Every callback converts the request, runs the Simulator call in the physics thread (``PhysicsLoop.call``, between
two steps) and converts the result back. A failure is ``success=false`` with a message naming what was wrong.
Requests are checked against the limits below (docs/CONTRACTS.md "Limits") before anything runs; beyond them the
reply is ``success=false`` and nothing changes.
"""
import numpy as np
import rospy
from gazebo_msgs.msg import LinkState, ModelState
from gazebo_msgs.srv import (DeleteModel, DeleteModelResponse, GetLinkProperties, GetLinkPropertiesResponse,
                             GetLinkState, GetLinkStateResponse, GetModelState, GetModelStateResponse,
                             GetWorldProperties, GetWorldPropertiesResponse, SetLinkState, SetLinkStateRequest,
                             SetLinkStateResponse, SetModelState, SetModelStateRequest, SetModelStateResponse,
                             SpawnModel, SpawnModelResponse)
from geometry_msgs.msg import Twist, Vector3
from std_srvs.srv import Empty, EmptyResponse, SetBool, SetBoolResponse

import rovi_msgs.srv as rs
from ros_utils import transforms as tf

from .exceptions import BulletSimError, ModelError
from .model_xml import MAX_MODEL_XML_BYTES, parse_model_xml  # noqa: F401 (the limit is re-exported)

WORLD_FRAMES = ("", "world", "map")       # Gazebo's names of the world frame
MAX_POSITION_M = 1000.0                   # |x|, |y|, |z| of a spawn or set_model_state pose (the cell is ~2 m wide)
MAX_MESSAGE_CHARS = 400                   # a reply's status_message
MAX_TWIST = 1000.0                        # |component| of a set_model_state twist [m/s, rad/s]


def twist_msg(twist):
    return Twist(linear=Vector3(*twist[:3]), angular=Vector3(*twist[3:]))


def twist_array(msg):
    return np.array([msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z])


def short_message(error, max_chars=MAX_MESSAGE_CHARS):
    """An error's text for a reply, at most ``max_chars`` (a request's huge name is never quoted back whole)."""
    text = str(error)
    return text if len(text) <= max_chars else text[:max_chars] + f"... ({len(text)} characters)"


def check_pose_range(world_T, where):
    """Refuse a pose whose position is beyond ``MAX_POSITION_M`` (finiteness is checked by the conversion)."""
    if np.any(np.abs(world_T[:3, 3]) > MAX_POSITION_M):
        raise ModelError(f"{where}: position {world_T[:3, 3].tolist()} m is beyond +-{MAX_POSITION_M} m")
    return world_T


def check_twist(twist, where):
    if not (np.all(np.isfinite(twist)) and np.all(np.abs(twist) <= MAX_TWIST)):
        raise ModelError(f"{where}: twist {twist.tolist()} must be finite with |components| <= {MAX_TWIST}")
    return twist


class _Base:
    def __init__(self, loop):
        self._loop = loop
        self._sim = loop.sim

    def _run(self, response, fn):
        """Call fn in the physics thread; fill success/status_message of ``response``; None on failure."""
        try:
            result = self._loop.call(fn)
            response.success, response.status_message = True, ""
            return result
        except (BulletSimError, ValueError) as e:
            response.success, response.status_message = False, short_message(e)
            rospy.logwarn_throttle(1.0, f"bullet_sim: {response.status_message}")
            return None


class GazeboServices(_Base):
    """gazebo_msgs model services under ``namespace``. ``static_models``: the names of the world's static models
    (the node knows them from the world file); spawned ones are added as they come."""

    def __init__(self, loop, namespace="/gazebo", static_models=()):
        super().__init__(loop)
        self.static_models = set(static_models)
        ns = namespace.rstrip("/")
        S = rospy.Service
        self._services = [
            S(f"{ns}/get_model_state", GetModelState, self._get_model_state),
            S(f"{ns}/set_model_state", SetModelState, self._set_model_state),
            S(f"{ns}/spawn_sdf_model", SpawnModel, self._spawn),
            S(f"{ns}/spawn_urdf_model", SpawnModel, self._spawn),
            S(f"{ns}/delete_model", DeleteModel, self._delete),
            S(f"{ns}/get_world_properties", GetWorldProperties, self._world_properties),
            S(f"{ns}/get_link_state", GetLinkState, self._get_link_state),
            S(f"{ns}/set_link_state", SetLinkState, self._set_link_state),
            S(f"{ns}/get_link_properties", GetLinkProperties, self._get_link_properties),
            S(f"{ns}/pause_physics", Empty, self._pause), S(f"{ns}/unpause_physics", Empty, self._unpause),
            S(f"{ns}/reset_world", Empty, self._reset),
        ]
        # Gazebo also takes the two teleports as topics (``rostopic pub /gazebo/set_link_state ...``)
        self._subscribers = [
            rospy.Subscriber(f"{ns}/set_model_state", ModelState, lambda msg: self._warn_if_failed(
                self._set_model_state(SetModelStateRequest(model_state=msg)), "set_model_state topic")),
            rospy.Subscriber(f"{ns}/set_link_state", LinkState, lambda msg: self._warn_if_failed(
                self._set_link_state(SetLinkStateRequest(link_state=msg)), "set_link_state topic")),
        ]

    @staticmethod
    def _warn_if_failed(res, what):
        """A topic has no reply: a failed teleport is a warning."""
        if not res.success:
            rospy.logwarn_throttle(1.0, f"bullet_sim: {what}: {res.status_message}")

    def _reference(self, frame):
        """world_T_ref of a reference frame: '', 'world' or 'map', a model name, or 'model::link'."""
        if frame in WORLD_FRAMES:
            return np.eye(4)
        if "::" in frame:
            model, link = frame.split("::", 1)
            return self._sim.get_link_state(model, link)[0]
        return self._sim.get_model_state(frame)[0]

    def _spawn(self, req):
        res = SpawnModelResponse()
        name = req.model_name[:80]                       # quoted in messages: never a huge value
        try:        # parsed here, in the service thread: the physics thread only loads the model
            spec = parse_model_xml(req.model_xml, f"spawn '{name}': model_xml")
            ref_T_model = tf.from_pose_msg(req.initial_pose, f"initial_pose of '{name}'")
        except ValueError as e:
            res.success, res.status_message = False, short_message(e)
            return res

        def fn():
            world_T_spawn = check_pose_range(self._reference(req.reference_frame) @ ref_T_model,
                                             f"spawn '{name}'")
            check_pose_range(world_T_spawn @ spec.spawn_T_model, f"spawn '{name}' (with the SDF model pose)")
            self._sim.spawn_model_xml(req.model_name, spec, world_T_spawn)
            if spec.static:
                self.static_models.add(req.model_name)
        self._run(res, fn)
        return res

    def _delete(self, req):
        res = DeleteModelResponse()
        self._run(res, lambda: self._sim.delete_model(req.model_name))
        if res.success:
            self.static_models.discard(req.model_name)
        return res

    def _get_model_state(self, req):
        res = GetModelStateResponse()

        def fn():
            world_T_model, twist = self._sim.get_model_state(req.model_name)
            return tf.invert(self._reference(req.relative_entity_name)) @ world_T_model, twist, self._sim.time_s
        out = self._run(res, fn)
        if out is not None:
            res.pose, res.twist = tf.to_pose_msg(out[0]), twist_msg(out[1])
            res.header.stamp = rospy.Time.from_sec(out[2])
            res.header.frame_id = req.relative_entity_name or "world"
        return res

    def _set_model_state(self, req):
        res = SetModelStateResponse()
        s = req.model_state

        def fn():
            ref_T_model = tf.from_pose_msg(s.pose, f"pose of '{s.model_name}'")
            world_T_model = check_pose_range(self._reference(s.reference_frame) @ ref_T_model,
                                             f"set_model_state '{s.model_name}'")
            self._sim.set_model_state(s.model_name, world_T_model,
                                      check_twist(twist_array(s.twist), f"set_model_state '{s.model_name}'"))
        self._run(res, fn)
        return res

    def _get_link_state(self, req):
        res = GetLinkStateResponse()

        def fn():
            if "::" not in req.link_name:
                raise ValueError(f"link_name '{req.link_name}' must be 'model::link', e.g. 'ur5::tcp'")
            model, link = req.link_name.split("::", 1)
            world_T_link, twist = self._sim.get_link_state(model, link)
            return tf.invert(self._reference(req.reference_frame)) @ world_T_link, twist
        out = self._run(res, fn)
        if out is not None:
            res.link_state = LinkState(link_name=req.link_name, pose=tf.to_pose_msg(out[0]),
                                       twist=twist_msg(out[1]), reference_frame=req.reference_frame or "world")
        return res

    def _set_link_state(self, req):
        res = SetLinkStateResponse()
        s = req.link_state

        def fn():
            if "::" not in s.link_name:
                raise ValueError(f"link_name '{s.link_name[:80]}' must be 'model::link', e.g. 'milk1::milk_link'")
            model, link = s.link_name.split("::", 1)
            ref_T_link = tf.from_pose_msg(s.pose, f"pose of '{s.link_name[:80]}'")
            world_T_link = check_pose_range(self._reference(s.reference_frame) @ ref_T_link,
                                            f"set_link_state '{s.link_name[:80]}'")
            self._sim.set_link_state(model, link, world_T_link,
                                     check_twist(twist_array(s.twist), f"set_link_state '{s.link_name[:80]}'"))
        self._run(res, fn)
        return res

    def _get_link_properties(self, req):
        res = GetLinkPropertiesResponse()

        def fn():
            if "::" not in req.link_name:
                raise ValueError(f"link_name '{req.link_name[:80]}' must be 'model::link', e.g. 'milk1::milk_link'")
            return self._sim.link_properties(*req.link_name.split("::", 1))
        out = self._run(res, fn)
        if out is not None:
            mass_kg, link_T_inertial, inertia = out
            res.com, res.gravity_mode, res.mass = tf.to_pose_msg(link_T_inertial), True, mass_kg
            res.ixx, res.iyy, res.izz = inertia            # principal axes: the products of inertia are zero
            res.ixy = res.ixz = res.iyz = 0.0
        return res

    def _world_properties(self, req):
        res = GetWorldPropertiesResponse()
        out = self._run(res, lambda: (self._sim.time_s, self._sim.model_names()))
        if out is not None:
            res.sim_time, res.model_names = out
            res.rendering_enabled = self._sim.config.gui
        return res

    def _empty(self, fn):
        """std_srvs/Empty has no success field: a failure (e.g. the loop shutting down) is a service error."""
        try:
            fn()
        except BulletSimError as e:
            raise rospy.ServiceException(short_message(e)) from None
        return EmptyResponse()

    def _pause(self, req):
        return self._empty(self._loop.pause)

    def _unpause(self, req):
        return self._empty(self._loop.unpause)

    def _reset(self, req):
        return self._empty(lambda: self._loop.call(self._sim.reset_world))


class SimExtras(_Base):
    """The sim-only services under the node's private namespace. ``rig``: the SensorRig (None: no sensor
    services); ``static_models``: a set of static model names (GazeboServices.static_models, kept up to date)."""

    def __init__(self, loop, rig=None, static_models=frozenset()):
        super().__init__(loop)
        self._rig = rig
        self._static = static_models
        sim = self._sim
        robot_links = sim.config.robot_links
        # the jaw links whose friction anchor the config sets (the release switches them off)
        self._anchored_links = [link for link, contact in robot_links.items() if contact.friction_anchor is not None]
        S = rospy.Service
        self._services = [S("~step", rs.Step, self._step),
                          S("~set_release_contact", SetBool, self._release_contact)]
        if rig is not None:
            self._services += [S("~capture", rs.Capture, self._capture), S("~set_projector", SetBool, self._projector),
                               S("~set_sensor_noise", rs.SetSensorNoise, self._sensor_noise)]

    def _step(self, req):
        res = rs.StepResponse()
        try:
            res.sim_time = self._loop.step(req.steps)
            res.success = True
        except BulletSimError as e:
            res.success, res.status_message, res.sim_time = False, short_message(e), self._sim.time_s
        return res

    def _capture(self, req):
        res = rs.CaptureResponse()
        out = self._run(res, lambda: self._rig.capture(req.sensor))
        if out is not None:
            res.header = out
        return res

    def _projector(self, req):
        try:
            self._loop.call(lambda: self._rig.set_projector(bool(req.data)))
        except BulletSimError as e:
            return SetBoolResponse(success=False, message=short_message(e))
        return SetBoolResponse(success=True, message=f"projector {'on' if req.data else 'off'}")

    def _sensor_noise(self, req):
        res = rs.SetSensorNoiseResponse()
        self._run(res, lambda: self._rig.set_scene_noise(req.kinect_depth_sigma_m, req.camera_intensity_sigma,
                                                         int(req.seed), req.kinect_dropout_ratio,
                                                         req.kinect_edge_sigma_m))
        return res

    def _anchored_models(self):
        """The movable models whose contact settings have a friction anchor (the objects the gripper holds)."""
        sim, contacts = self._sim, self._sim.config.model_contacts
        robot = sim.config.robot_name
        return [name for name in sim.model_names() if name != robot and name not in self._static
                and getattr(contacts.get(sim.model_type(name)), "friction_anchor", None) is not None]

    def _release_contact(self, req):
        """data true (releasing): friction anchors off on the jaw links and the movable anchored models, so no
        stale anchored contact point drags an object with the opening jaw; false: the configured settings back
        (the carry needs the anchors), as the in-process SimWorkcell.set_release_contact does."""
        sim, robot = self._sim, self._sim.config.robot_name

        def fn():
            models = self._anchored_models()
            if req.data:
                sim.set_friction_anchors(robot, False, links=self._anchored_links)
                for name in models:
                    sim.set_friction_anchors(name, False)
            else:
                sim.restore_contact_settings(robot)
                for name in models:
                    sim.restore_contact_settings(name)
            return len(models)
        try:
            n = self._loop.call(fn)
        except (BulletSimError, ValueError) as e:
            return SetBoolResponse(success=False, message=short_message(e))
        state = "off (releasing)" if req.data else "as configured (holding)"
        return SetBoolResponse(success=True, message=f"friction anchors {state} on {len(self._anchored_links)} "
                                                     f"jaw links and {n} models")

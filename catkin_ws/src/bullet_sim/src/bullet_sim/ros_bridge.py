"""The ROS side of bullet_sim (imports rospy; used only by ``scripts/bullet_sim_node`` and rostests).

Every callback converts the message, delegates to the Simulator through ``PhysicsLoop.call`` (so it runs in the
physics thread between two steps) and converts the result back. Failures become ``success=false`` with a message.
"""
import time

import numpy as np
import rospy
from geometry_msgs.msg import Twist, Vector3
from rosgraph_msgs.msg import Clock
from rospy.rostime import _set_rostime   # what rospy's own /clock callback calls; no public API exists
from std_srvs.srv import Empty, EmptyResponse, SetBool, SetBoolResponse

import rovi_msgs.msg as rm
import rovi_msgs.srv as rs
from ros_utils import transforms as tf
from rovi_control.controller_interface import ControllerContext, ros_interface_factory

from .exceptions import BulletSimError

WORLD_FRAMES = ("", "world")


def _twist_msg(tw):
    return Twist(linear=Vector3(*tw[:3]), angular=Vector3(*tw[3:]))


def _twist_array(msg):
    return np.array([msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z])


class OnStep:
    """The per-step hook: /clock at ``clock_rate_hz``, ~model_states at ``model_states_rate_hz`` and the sensor rig.

    Rates are in sim time; a publisher with no subscriber costs one connection check. /clock is also capped at
    ``clock_max_wall_rate_hz`` in wall time (0: no cap), so running many times faster than real time does not
    multiply its cost; the last step's time is always published when the loop pauses or a step request ends.
    """

    def __init__(self, sim, clock_rate_hz, model_states_rate_hz, rig=None, clock_max_wall_rate_hz=0.0):
        self._clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self._own_clock = _stop_listening_to_own_clock()
        self._clock_min_wall_period_s = 1.0 / clock_max_wall_rate_hz if clock_max_wall_rate_hz > 0 else 0.0
        self._clock_next_wall_s = 0.0
        self._clock_published_s = None
        self._states = rospy.Publisher("~model_states", rm.ModelStates, queue_size=1)
        self._clock_every = max(1, int(round(1.0 / (clock_rate_hz * sim.dt_s))))
        self._states_every = max(1, int(round(1.0 / (model_states_rate_hz * sim.dt_s))))
        self._rig = rig
        self.publish_clock(sim)

    def flush(self, sim):
        """Publish the current time if the wall-time cap held it back (the loop calls this when it pauses)."""
        if self._clock_published_s != sim.time_s:
            self.publish_clock(sim)

    def publish_clock(self, sim):
        self._clock_published_s = sim.time_s
        now = rospy.Time.from_sec(sim.time_s)
        if self._own_clock:
            _set_rostime(now)
        self._clock.publish(Clock(clock=now))

    def __call__(self, sim):
        n = sim.step_count
        if n % self._clock_every == 0:
            if self._clock_min_wall_period_s:
                now_s = time.monotonic()
                if now_s >= self._clock_next_wall_s:
                    self._clock_next_wall_s = now_s + self._clock_min_wall_period_s
                    self.publish_clock(sim)
            else:
                self.publish_clock(sim)
        if n % self._states_every == 0 and self._states.get_num_connections() > 0:
            names, Ts, tws = sim.model_states()
            msg = rm.ModelStates(name=names, pose=[tf.to_pose_msg(T) for T in Ts], twist=[_twist_msg(t) for t in tws])
            msg.header.stamp = rospy.Time.from_sec(sim.time_s)
            msg.header.frame_id = "world"
            self._states.publish(msg)
        if self._rig is not None:
            self._rig.update(sim.time_s)


def _stop_listening_to_own_clock():
    """With use_sim_time, rospy subscribes every node to /clock, this one included: each clock message would
    travel through a loopback socket back into the process that made it (the costliest part of publishing it at
    a high real-time factor). The clock's owner instead sets rospy's time directly, as the subscriber's callback
    would (rospy has no public API for this). Returns True if it did."""
    from rospy.impl import simtime
    sub = getattr(simtime, "_clock_sub", None)
    if sub is None:
        return False
    sub.unregister()
    simtime._clock_sub = None
    return True


class SimServices:
    """The Gazebo-like services under the node's private namespace (e.g. /bullet_sim/spawn_model)."""

    def __init__(self, loop, rig=None):
        self._loop = loop
        self._sim = loop.sim
        self._rig = rig
        S = rospy.Service
        self._services = [
            S("~spawn_model", rs.SpawnModel, self._spawn), S("~delete_model", rs.DeleteModel, self._delete),
            S("~get_model_state", rs.GetModelState, self._get_model_state),
            S("~set_model_state", rs.SetModelState, self._set_model_state),
            S("~get_link_state", rs.GetLinkState, self._get_link_state),
            S("~get_world_properties", rs.GetWorldProperties, self._world_properties),
            S("~pause_physics", Empty, self._pause), S("~unpause_physics", Empty, self._unpause),
            S("~reset_world", Empty, self._reset), S("~step", rs.Step, self._step),
        ]
        if rig is not None:
            self._services += [S("~capture", rs.Capture, self._capture), S("~set_projector", SetBool, self._projector)]

    def _reference(self, frame):
        """world_T_ref of a reference frame: '' or 'world', a model name, or 'model::link'."""
        if frame in WORLD_FRAMES:
            return np.eye(4)
        if "::" in frame:
            model, link = frame.split("::", 1)
            return self._sim.get_link_state(model, link)[0]
        return self._sim.get_model_state(frame)[0]

    def _run(self, response, fn):
        """Call fn in the physics thread; fill success/status_message of ``response``."""
        try:
            result = self._loop.call(fn)
            response.success, response.status_message = True, ""
            return result
        except (BulletSimError, ValueError) as e:
            response.success, response.status_message = False, str(e)
            rospy.logwarn_throttle(1.0, f"bullet_sim: {e}")
            return None

    def _spawn(self, req):
        res = rs.SpawnModelResponse()

        def fn():
            ref_T_model = tf.from_pose_msg(req.initial_pose, f"initial_pose of '{req.model_name}'")
            model_type = req.model_type or req.model_name.rstrip("0123456789")
            self._sim.spawn_model(req.model_name, model_type, self._reference(req.reference_frame) @ ref_T_model)
        self._run(res, fn)
        return res

    def _delete(self, req):
        res = rs.DeleteModelResponse()
        self._run(res, lambda: self._sim.delete_model(req.model_name))
        return res

    def _get_model_state(self, req):
        res = rs.GetModelStateResponse()

        def fn():
            world_T_model, twist = self._sim.get_model_state(req.model_name)
            return tf.invert(self._reference(req.relative_entity_name)) @ world_T_model, twist, self._sim.time_s
        out = self._run(res, fn)
        if out is not None:
            res.pose, res.twist = tf.to_pose_msg(out[0]), _twist_msg(out[1])
            res.header.stamp = rospy.Time.from_sec(out[2])
            res.header.frame_id = req.relative_entity_name or "world"
        return res

    def _set_model_state(self, req):
        res = rs.SetModelStateResponse()
        s = req.model_state

        def fn():
            ref_T_model = tf.from_pose_msg(s.pose, f"pose of '{s.model_name}'")
            self._sim.set_model_state(s.model_name, self._reference(s.reference_frame) @ ref_T_model,
                                      _twist_array(s.twist))
        self._run(res, fn)
        return res

    def _get_link_state(self, req):
        res = rs.GetLinkStateResponse()

        def fn():
            if "::" not in req.link_name:
                raise ValueError(f"link_name '{req.link_name}' must be 'model::link', e.g. 'ur5::tcp'")
            model, link = req.link_name.split("::", 1)
            world_T_link, twist = self._sim.get_link_state(model, link)
            return tf.invert(self._reference(req.reference_frame)) @ world_T_link, twist
        out = self._run(res, fn)
        if out is not None:
            res.link_state = rm.LinkState(link_name=req.link_name, pose=tf.to_pose_msg(out[0]),
                                          twist=_twist_msg(out[1]), reference_frame=req.reference_frame or "world")
        return res

    def _world_properties(self, req):
        res = rs.GetWorldPropertiesResponse()
        out = self._run(res, lambda: (self._sim.time_s, self._sim.model_names()))
        if out is not None:
            res.sim_time, res.model_names = out
            res.rendering_enabled = self._sim.config.gui
            res.paused = self._loop.paused
            res.time_step = self._sim.dt_s
        return res

    def _pause(self, req):
        self._loop.pause()
        return EmptyResponse()

    def _unpause(self, req):
        self._loop.unpause()
        return EmptyResponse()

    def _reset(self, req):
        self._loop.call(self._sim.reset_world)
        return EmptyResponse()

    def _step(self, req):
        res = rs.StepResponse()
        try:
            res.sim_time = self._loop.step(req.steps)
            res.success = True
        except BulletSimError as e:
            res.success, res.status_message, res.sim_time = False, str(e), self._sim.time_s
        return res

    def _capture(self, req):
        res = rs.CaptureResponse()
        out = self._run(res, lambda: self._rig.capture(req.sensor))
        if out is not None:
            res.header = out
        return res

    def _projector(self, req):
        self._loop.call(lambda: self._rig.set_projector(bool(req.data)))
        return SetBoolResponse(success=True, message=f"projector {'on' if req.data else 'off'}")


def attach_controllers(sim, loop):
    """Give every loaded controller the ROS interface it declares (``Controller.ros_interface``)."""
    context = ControllerContext(now_s=lambda: loop.sim.time_s)
    adapters = []
    for name in sim.controller_manager.names:
        c = sim.controller(name)
        factory = ros_interface_factory(c)
        if factory is None:
            rospy.logwarn(f"bullet_sim: controller '{name}' ({type(c).__name__}) has no ROS interface")
            continue
        adapters.append(factory(c, context))
    return adapters

"""The ROS side of bullet_sim's physics loop (imports rospy; used only by ``scripts/bullet_sim_node``).

- :class:`NodeConfig`: the node's private parameters.
- :class:`OnStep`: what runs after every physics step: /clock, the model states, the robot's contacts
  (``bullet_sim.ros_contacts``) and the sensor rig, each at its rate in sim time.
- :func:`attach_controllers`: every in-loop controller gets the ROS interface it declares; the controller_manager
  services (list, load, switch, unload: rovi_control.ros_controller_manager).
The services are in ``bullet_sim.ros_services``.
"""
import time
from dataclasses import dataclass, field

import rospy
from gazebo_msgs.msg import LinkStates, ModelStates
from rosgraph_msgs.msg import Clock
from rospy.rostime import _set_rostime   # what rospy's own /clock callback calls; no public API exists

from ros_utils import transforms as tf
from ros_utils.params import load_config
from ros_utils.publishers import synchronous_publisher
from rovi_control.controller_interface import ControllerContext

from .config import SimConfig
from .physics_loop import MAX_STEPS_PER_CALL
from .ros_contacts import ContactPublisher
from .ros_services import twist_msg


@dataclass
class NodeConfig:
    gui: bool = False
    real_time_factor: float = 1.0
    paused: bool = False
    world: str = ""
    objects: bool = False
    obstacles: bool = True
    seed: int = 0
    time_step_s: float = 0.001
    clock_rate_hz: float = 250.0          # /clock in sim time (each message costs ~30 us of the step budget)
    # ... and at most this often in wall time: faster than real time, each clock message costs the same while
    # the sim time between two grows; 0 = no cap. Every node with use_sim_time receives each one, and each wakes
    # every thread of theirs that sleeps in sim time (rospy timers, actionlib's status): 100 Hz keeps their waits
    # within 10 ms of wall time; measured at real_time_factor 0, 500 -> 100 Hz (with /joint_states at 50 Hz) took
    # a pick-and-place trial through the graph from 8.9 to 7.6 s of wall time
    clock_max_wall_rate_hz: float = 100.0
    # while paused, /clock goes on at this rate in wall time with sim time standing still, as Gazebo keeps it
    # publishing (nodes that wait on /clock see the simulator alive); 0 = no clock while paused
    paused_clock_rate_hz: float = 10.0
    model_states_rate_hz: float = 50.0    # also <gazebo_namespace>/link_states (each only while subscribed)
    gazebo_namespace: str = "/gazebo"     # the gazebo_msgs services and model_states, as gazebo_ros serves them
    contacts_check_period_s: float = 0.01  # sim time between two checks of the robot's contacts (~contacts)
    # contacts with these models are not reported: the table the robot stands on, the ground
    contacts_ignore_models: list = field(default_factory=lambda: ["table", "ground_plane"])
    sensors_enabled: bool = True
    # the most physics steps one ~step request may run (100 s of sim time at 1 kHz); larger ones are refused, so
    # that no request holds the physics thread (and with it every service) for long
    max_steps_per_call: int = MAX_STEPS_PER_CALL
    physics: dict = field(default_factory=dict)
    controllers: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)

    def validate(self):
        if self.real_time_factor < 0:
            raise ValueError(f"real_time_factor must be >= 0, got {self.real_time_factor}")
        if self.clock_rate_hz <= 0 or self.model_states_rate_hz <= 0:
            raise ValueError("clock_rate_hz and model_states_rate_hz must be > 0")
        if not 0 <= self.paused_clock_rate_hz <= 1000:
            raise ValueError(f"paused_clock_rate_hz must be in [0, 1000], got {self.paused_clock_rate_hz}")
        if self.clock_max_wall_rate_hz < 0:
            raise ValueError(f"clock_max_wall_rate_hz must be >= 0, got {self.clock_max_wall_rate_hz}")
        if not self.gazebo_namespace.startswith("/"):
            raise ValueError(f"gazebo_namespace must be absolute (e.g. /gazebo), got '{self.gazebo_namespace}'")
        if not (isinstance(self.max_steps_per_call, int) and 1 <= self.max_steps_per_call <= 10 * MAX_STEPS_PER_CALL):
            raise ValueError(f"max_steps_per_call must be an integer in [1, {10 * MAX_STEPS_PER_CALL}], "
                             f"got {self.max_steps_per_call!r}")
        if not self.contacts_check_period_s > 0:
            raise ValueError(f"contacts_check_period_s must be > 0, got {self.contacts_check_period_s}")

    def sim_config(self, where):
        """The SimConfig: ~physics with the node's own keys on top."""
        data = dict(self.physics)
        data.update(gui=self.gui, world=self.world, objects=self.objects, obstacles=self.obstacles, seed=self.seed,
                    time_step_s=self.time_step_s)
        return load_config(SimConfig, data, where)


def _every(period_s, dt_s):
    return max(1, int(round(period_s / dt_s)))


class OnStep:
    """The per-step hook: /clock at ``clock_rate_hz``, the model states at ``model_states_rate_hz`` (on
    ``~model_states`` and ``<gazebo_namespace>/model_states``, the link states on ``<gazebo_namespace>/link_states``),
    the robot's contacts and the sensor rig; :meth:`idle` is the paused loop's hook (/clock, time unchanged).

    Rates are in sim time; a publisher with no subscriber costs one connection check. /clock is also capped at
    ``clock_max_wall_rate_hz`` in wall time (0: no cap), so running many times faster than real time does not
    multiply its cost; the last step's time is always published when the loop pauses or a step request ends.
    """

    def __init__(self, sim, cfg, rig=None):
        self._clock = synchronous_publisher("/clock", Clock)     # no per-subscriber yield (ros_utils.publishers)
        self._own_clock = _stop_listening_to_own_clock()
        rate = cfg.clock_max_wall_rate_hz
        self._clock_min_wall_period_s = 1.0 / rate if rate > 0 else 0.0
        self._clock_next_wall_s = 0.0
        self._clock_published_s = None
        ns = cfg.gazebo_namespace.rstrip("/")
        self._states = [rospy.Publisher(topic, ModelStates, queue_size=1)
                        for topic in ("~model_states", f"{ns}/model_states")]
        self._link_states = rospy.Publisher(f"{ns}/link_states", LinkStates, queue_size=1)
        self._clock_every = _every(1.0 / cfg.clock_rate_hz, sim.dt_s)
        self._states_every = _every(1.0 / cfg.model_states_rate_hz, sim.dt_s)
        self._contacts = None
        if sim.robot is not None:
            self._contacts = ContactPublisher(sim.config.robot_name, _every(cfg.contacts_check_period_s, sim.dt_s),
                                              cfg.contacts_ignore_models)
        self._rig = rig
        self.publish_clock(sim)

    def flush(self, sim):
        """Publish the current time if the wall-time cap held it back (the loop calls this when it pauses)."""
        if self._clock_published_s != sim.time_s:
            self.publish_clock(sim)

    def idle(self, sim):
        """While paused: the clock again, sim time unchanged (Gazebo goes on publishing it while paused)."""
        self.publish_clock(sim)

    def publish_clock(self, sim):
        self._clock_published_s = sim.time_s
        now = rospy.Time.from_sec(sim.time_s)
        if self._own_clock:
            _set_rostime(now)
        self._clock.publish(Clock(clock=now))

    def _publish_states(self, sim):
        watched = [p for p in self._states if p.get_num_connections() > 0]
        if watched:
            names, Ts, tws = sim.model_states()
            msg = ModelStates(name=names, pose=[tf.to_pose_msg(T) for T in Ts], twist=[twist_msg(t) for t in tws])
            for pub in watched:
                pub.publish(msg)
        if self._link_states.get_num_connections() > 0:
            names, Ts, tws = sim.link_states()
            self._link_states.publish(LinkStates(name=names, pose=[tf.to_pose_msg(T) for T in Ts],
                                                 twist=[twist_msg(t) for t in tws]))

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
        if n % self._states_every == 0:
            self._publish_states(sim)
        if self._contacts is not None:
            self._contacts.update(sim)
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


def attach_controllers(sim, loop, configs=None):
    """Give every loaded controller the ROS interface it declares (``Controller.ros_interface``) and serve the
    controller_manager services (rovi_control.ros_controller_manager), each change run in the physics thread."""
    from rovi_control.ros_controller_manager import ControllerManagerRos
    context = ControllerContext(now_s=lambda: loop.sim.time_s)
    return ControllerManagerRos(sim.controller_manager, loop.call, context, configs)

"""``~contacts`` (gazebo_msgs/ContactsState): the robot's contacts with other models, for evaluation.

Checked every ``check_every_steps`` physics steps (10 ms of sim time by default, as the in-process TrajectoryRunner
checks), published only when non-empty and someone listens. One ContactState per (robot link, model, link) pair,
named the Gazebo way (``model::link::collision``); ``depths`` are penetrations [m] (>= 0), ``contact_positions``
the points on the robot's surface in the world frame. The models in ``ignore_models`` (the table the robot stands
on, the ground) and the robot's self-contacts are left out.
"""
from collections import OrderedDict

import rospy
from gazebo_msgs.msg import ContactsState, ContactState
from geometry_msgs.msg import Vector3, Wrench

COLLISION_SUFFIX = "collision"    # Gazebo names a contact's geometry model::link::collision


def robot_contact_groups(points, robot, ignore_models=()):
    """``{(robot link, model, link): [ContactPoint]}`` of the robot's contact points (side A on the robot), in
    the order first seen, without self-contacts and ``ignore_models``."""
    groups = OrderedDict()
    ignored = set(ignore_models) | {robot}
    for p in points:
        if p.model_a != robot or p.model_b in ignored:
            continue
        groups.setdefault((p.link_a, p.model_b, p.link_b), []).append(p)
    return groups


def contacts_msg(groups, robot, stamp_s, frame_id="world"):
    """gazebo_msgs/ContactsState of ``robot_contact_groups``; per point its penetration depth and its normal force
    (in ``info``: the query reports no normal direction, so the wrench fields stay empty)."""
    msg = ContactsState()
    msg.header.stamp = rospy.Time.from_sec(float(stamp_s))
    msg.header.frame_id = frame_id
    for (link_a, model_b, link_b), points in groups.items():
        forces = ", ".join(f"{p.normal_force_n:.3f}" for p in points)
        msg.states.append(ContactState(
            info=f"normal_force_n: [{forces}]",
            collision1_name=f"{robot}::{link_a}::{COLLISION_SUFFIX}",
            collision2_name=f"{model_b}::{link_b}::{COLLISION_SUFFIX}",
            wrenches=[], total_wrench=Wrench(),
            contact_positions=[Vector3(*map(float, p.position_world)) for p in points], contact_normals=[],
            depths=[max(0.0, -p.distance_m) for p in points]))
    return msg


class ContactPublisher:
    """Publishes the robot's contacts on ``topic``; ``update(sim)`` is called after every physics step."""

    def __init__(self, robot, check_every_steps, ignore_models=(), topic="~contacts", queue_size=100):
        if int(check_every_steps) < 1:
            raise ValueError(f"contacts: check_every_steps must be >= 1, got {check_every_steps!r}")
        self.robot = robot
        self.check_every_steps = int(check_every_steps)
        self.ignore_models = tuple(ignore_models)
        # every contact message matters to an evaluation: a queue of 1 s of checks at 10 ms
        self._pub = rospy.Publisher(topic, ContactsState, queue_size=queue_size)

    def update(self, sim):
        if sim.step_count % self.check_every_steps or self._pub.get_num_connections() == 0:
            return
        groups = robot_contact_groups(sim.contacts(self.robot), self.robot, self.ignore_models)
        if groups:
            self._pub.publish(contacts_msg(groups, self.robot, sim.time_s))

#!/usr/bin/env python3
"""Checker of workcell_markers.test: the node's latched ~world MarkerArray is the scenario's scene in the world
frame: one namespace per model (the table, both pads, each obstacle of the scenario, the object), each model's
markers of the types of its URDF collision primitives, at the poses the scenario and the world file give.

Private parameters: ~scenario (YAML), ~topic (the MarkerArray, default /workcell_markers/world)."""
import math
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
from visualization_msgs.msg import Marker, MarkerArray

import rovi_models
from ros_utils import transforms as tf
from rovi_system.markers import model_shapes
from rovi_system.pipeline.scene import PAD_TOP_Z_M, scenario_obstacles
from rovi_system.scenario import PICK_AREA_XY, PLACE_AREA_XY, load_scenario, object_instance_name

TYPES = {"box": Marker.CUBE, "cylinder": Marker.CYLINDER, "sphere": Marker.SPHERE, "convex": Marker.TRIANGLE_LIST}


class CheckWorkcellMarkers(unittest.TestCase):
    def setUp(self):
        self.scenario = load_scenario(rospy.get_param("~scenario"))
        got, self.arrays = threading.Event(), []

        def on_array(msg):
            self.arrays.append(msg)
            got.set()

        rospy.Subscriber(rospy.get_param("~topic", "/workcell_markers/world"), MarkerArray, on_array)
        self.assertTrue(got.wait(120.0), "no world MarkerArray (it is latched: one is published at the start)")
        self.groups = {}
        for m in self.arrays[-1].markers:
            self.groups.setdefault(m.ns, []).append(m)

    def assert_model(self, ns, model_type, world_T_model):
        group = sorted(self.groups[ns], key=lambda m: m.id)
        shapes = model_shapes(model_type)
        self.assertEqual([m.type for m in group], [TYPES[s.kind] for s in shapes], ns)
        for m, shape in zip(group, shapes):
            self.assertEqual(m.header.frame_id, "world")
            np.testing.assert_allclose(tf.from_pose_msg(m.pose), world_T_model @ shape.origin, atol=1e-6,
                                       err_msg=f"{ns} marker {m.id}")

    def test_world_markers_are_the_scenario(self):
        obstacles = scenario_obstacles(self.scenario)
        obj = object_instance_name(self.scenario.object)
        expected = {"table/table", "pads/pick_pad", "pads/place_pad", f"objects/{obj}"} | \
            {f"obstacles/{o.name}" for o in obstacles}
        self.assertEqual(set(self.groups), expected)
        for o in obstacles:
            self.assert_model(f"obstacles/{o.name}", o.model, o.world_T_model)
        pick = self.scenario.pick
        self.assert_model(f"objects/{obj}", self.scenario.object,
                          tf.make_transform((pick.x, pick.y, PAD_TOP_Z_M)) @ tf.rot_z(pick.yaw))
        for pad, area in (("pick_pad", PICK_AREA_XY), ("place_pad", PLACE_AREA_XY)):
            (m,) = self.groups[f"pads/{pad}"]
            x, y = m.pose.position.x, m.pose.position.y
            np.testing.assert_allclose((x - m.scale.x / 2, x + m.scale.x / 2, y - m.scale.y / 2, y + m.scale.y / 2),
                                       area, atol=1e-3, err_msg=pad)
            self.assertTrue(math.isclose(m.pose.position.z + m.scale.z / 2, PAD_TOP_Z_M, abs_tol=1e-6), pad)
        table = next(m for m in rovi_models.load_world().models if m.type == "table")
        self.assertEqual(len(self.groups["table/table"]), len(model_shapes("table")) - 2)
        top_z = max(m.pose.position.z + m.scale.z / 2 for m in self.groups["table/table"])
        self.assertAlmostEqual(top_z, table.world_T_model[2, 3] + 0.10, places=6)


if __name__ == "__main__":
    rospy.init_node("check_workcell_markers")
    rostest.rosrun("rovi_system", "check_workcell_markers", CheckWorkcellMarkers, sys.argv)

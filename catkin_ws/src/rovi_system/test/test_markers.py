"""rovi_system.markers without a roscore: the world markers are the scenario's models as their collision primitives
at their poses, and a trial's markers hold what was added to them."""
import math

import numpy as np
import pytest
from visualization_msgs.msg import Marker

import rovi_models
from ros_utils import transforms as tf
from rovi_system import markers
from rovi_system.pipeline.config import load_pipeline_config
from rovi_system.pipeline.grasp import grasp_candidates
from rovi_system.pipeline.scene import PAD_TOP_Z_M, scene_from_scenario
from rovi_system.scenario import PICK_AREA_XY, PLACE_AREA_XY, STANDARD_OBSTACLES, load_scenario
from rovi_system.pipeline.config import package_dir

TYPES = {"box": Marker.CUBE, "cylinder": Marker.CYLINDER, "sphere": Marker.SPHERE, "convex": Marker.TRIANGLE_LIST}


def pose_of(marker) -> np.ndarray:
    return tf.from_pose_msg(marker.pose)


@pytest.fixture(scope="module")
def scene():
    return scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"))


@pytest.fixture(scope="module")
def world_array(scene):
    return markers.world_markers(scene)


def by_ns(array):
    out = {}
    for m in array.markers:
        out.setdefault(m.ns, []).append(m)
    return out


def test_world_namespaces_are_the_scenes_models(world_array, scene):
    names = set(by_ns(world_array))
    expected = {"table/table", "pads/pick_pad", "pads/place_pad", f"objects/{scene.object_name}"} | \
        {f"obstacles/{n}" for n in STANDARD_OBSTACLES}
    assert names == expected
    assert all(m.header.frame_id == "world" and m.action == Marker.ADD for m in world_array.markers)
    ids = [(m.ns, m.id) for m in world_array.markers]
    assert len(ids) == len(set(ids)), "a (ns, id) pair twice: rviz would show one of them"


@pytest.mark.parametrize("category", ["obstacles", "objects"])
def test_models_are_their_primitives_at_their_poses(world_array, scene, category):
    placed = {f"obstacles/{o.name}": (o.model, o.world_T_model) for o in scene.obstacles}
    placed[f"objects/{scene.object_name}"] = (scene.object_model, scene.world_T_obj)
    for ns, group in by_ns(world_array).items():
        if not ns.startswith(category):
            continue
        model_type, world_T_model = placed[ns]
        shapes = markers.model_shapes(model_type)
        assert [m.id for m in group] == list(range(len(shapes)))
        for m, shape in zip(group, shapes):
            assert m.type == TYPES[shape.kind], (ns, m.id)
            np.testing.assert_allclose(pose_of(m), world_T_model @ shape.origin, atol=1e-6)
            if shape.kind == "box":
                np.testing.assert_allclose([m.scale.x, m.scale.y, m.scale.z], shape.size, rtol=1e-9)
            if shape.kind == "cylinder":
                np.testing.assert_allclose([m.scale.x, m.scale.z], [2 * shape.size[0], shape.size[1]], rtol=1e-9)
            if shape.kind == "convex":
                assert len(m.points) >= 12 and len(m.points) % 3 == 0


def test_object_stands_at_the_scenario_pick_pose(world_array, scene):
    scenario = load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml")
    first = by_ns(world_array)[f"objects/{scene.object_name}"][0]
    world_T_obj = pose_of(first) @ tf.invert(markers.model_shapes(scenario.object)[0].origin)
    np.testing.assert_allclose(world_T_obj[:3, 3], [scenario.pick.x, scenario.pick.y, PAD_TOP_Z_M], atol=1e-6)
    assert math.isclose(tf.yaw_of(world_T_obj), scenario.pick.yaw, abs_tol=1e-9)


@pytest.mark.parametrize("pad, area", [("pick_pad", PICK_AREA_XY), ("place_pad", PLACE_AREA_XY)])
def test_pads_cover_their_areas_with_the_top_at_pad_height(world_array, pad, area):
    (m,) = by_ns(world_array)[f"pads/{pad}"]
    assert m.type == Marker.CUBE
    x, y, z = m.pose.position.x, m.pose.position.y, m.pose.position.z
    footprint = (x - m.scale.x / 2, x + m.scale.x / 2, y - m.scale.y / 2, y + m.scale.y / 2)
    np.testing.assert_allclose(footprint, area, atol=1e-3)
    assert math.isclose(z + m.scale.z / 2, PAD_TOP_Z_M, abs_tol=1e-6)


def test_table_is_the_world_tables_other_primitives(world_array):
    table = next(m for m in rovi_models.load_world().models if m.type == "table")
    group = by_ns(world_array)["table/table"]
    assert len(group) == len(markers.model_shapes("table")) - 2          # the two pads are their own
    top_z = max(m.pose.position.z + m.scale.z / 2 for m in group)
    assert math.isclose(top_z, table.world_T_model[2, 3] + 0.10, abs_tol=1e-6)   # the main top, 10 cm above


def test_absent_object_has_no_marker(scene):
    import dataclasses
    array = markers.world_markers(dataclasses.replace(scene, world_T_obj=None))
    assert not any(m.ns.startswith("objects/") for m in array.markers)


def test_bad_colour_is_an_error_naming_it():
    with pytest.raises(ValueError, match="grasp_rgba"):
        markers.TrialMarkers(markers.MarkerConfig(grasp_rgba=(1.0, 2.0, 0.0, 1.0)))


def test_trial_markers_hold_what_was_added(scene):
    trial = markers.TrialMarkers()
    assert [m.action for m in trial.marker_array().markers] == [Marker.DELETEALL]
    leg = np.column_stack([np.linspace(0.1, 0.5, 50), np.full(50, 0.6), np.full(50, 1.0)])
    trial.add_planned_leg(leg)
    trial.add_planned_leg(leg[::-1])
    assert trial.add_executed_point((0.1, 0.6, 1.0))
    assert not trial.add_executed_point((0.1005, 0.6, 1.0))         # under executed_min_step_m
    assert trial.add_executed_point((0.11, 0.6, 1.0))
    config = load_pipeline_config()
    world_T_base = rovi_models.load_world().robot.world_T_base
    grasps = grasp_candidates(scene.world_T_obj, config.grasp(scene.object_model), config.motion, world_T_base)
    trial.set_grasps(grasps)
    estimate = scene.world_T_obj @ tf.make_transform((0.003, -0.002, 0.0)) @ tf.rot_z(0.05)
    trial.set_estimate(scene.object_model, estimate)
    trial.set_truth(scene.object_model, scene.world_T_obj)
    array = trial.marker_array()
    assert array.markers[0].action == Marker.DELETEALL
    groups = by_ns(array)
    assert [m.type for m in groups["planned_path"]] == [Marker.LINE_STRIP] * 2
    assert len(groups["planned_path"][0].points) == 50
    (executed,) = groups["executed_path"]
    assert executed.type == Marker.LINE_STRIP and len(executed.points) == 2
    assert len(groups["grasp_candidates"]) == len(grasps)
    for m, g in zip(groups["grasp_candidates"], grasps):
        assert m.type == Marker.ARROW
        np.testing.assert_allclose([[p.x, p.y, p.z] for p in m.points], [g.pre_pick[:3, 3], g.grasp[:3, 3]])
    for ns, world_T_obj in (("estimate", estimate), ("ground_truth", scene.world_T_obj)):
        group = groups[ns]
        arrows = [m for m in group if m.type == Marker.ARROW]
        assert len(arrows) == 3
        np.testing.assert_allclose([arrows[0].points[0].x, arrows[0].points[0].y], world_T_obj[:2, 3])
        shapes = [m for m in group if m.id >= 4]
        assert len(shapes) == len(markers.model_shapes(scene.object_model))
        np.testing.assert_allclose(pose_of(shapes[0]), world_T_obj @ markers.model_shapes(scene.object_model)[0].origin,
                                   atol=1e-6)
    colours = {ns: (groups[ns][-1].color.r, groups[ns][-1].color.g, groups[ns][-1].color.b)
               for ns in ("estimate", "ground_truth")}
    assert colours["estimate"] != colours["ground_truth"]
    trial.clear()
    assert len(trial.marker_array().markers) == 1


def test_tcp_path_maps_each_joint_state_through_the_kinematics():
    world_T_base = tf.make_transform((0.4, 0.55, 0.74))
    Q = np.zeros((3, 6))
    Q[:, 0] = [0.0, 0.1, 0.2]
    points = markers.tcp_path(world_T_base, lambda q: tf.make_transform((q[0], 0.0, 0.5)), Q)
    np.testing.assert_allclose(points, [[0.4, 0.55, 1.24], [0.5, 0.55, 1.24], [0.6, 0.55, 1.24]])

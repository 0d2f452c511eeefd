"""scene_state: a scene copied through snapshot/apply (and through the SetPlanningScene message) answers every
validity query as the original does: objects, attachments, allowed collisions, fingers, padding, base pose."""
import numpy as np
import pytest
from ros_utils.transforms import make_transform

import ur5_planner as up
from ur5_planner import scene_state

HOME = up.HOME_Q_RAD


def _client_scene():
    """A pipeline-like scene: the table, an obstacle, a carton attached at the TCP with its table contact allowed,
    half-closed fingers and another padding."""
    scene = up.PlanningScene(world_T_base=up.PlanningScene.from_world().world_T_base)
    import rovi_models
    table = next(m for m in rovi_models.load_world().models if m.type == "table")
    scene.add_model("table", "table", table.world_T_model)
    scene.add_model("bottle1", "bottle", make_transform((0.15, 0.85, 0.86)))
    tcp = scene.link_poses(HOME)["tcp"]
    scene.add_model("milk1", "milk", tcp @ make_transform((0.0, 0.0, -0.10)))
    scene.allow_collision("milk1", "table")
    scene.attach("milk1", HOME)
    scene.set_finger_opening(0.035)
    scene.set_padding(0.008)
    return scene


def _states(n=1500, seed=3):
    return HOME + np.random.default_rng(seed).uniform(-0.8, 0.8, (n, 6))


def _assert_same(a, b):
    Q = _states()
    va, vb = a.check_batch(Q), b.check_batch(Q)
    assert 0 < va.sum() < len(Q), "the sample must contain valid and invalid states to compare anything"
    np.testing.assert_array_equal(va, vb)
    assert sorted(a.object_names()) == sorted(b.object_names())
    assert a.attached_objects() == b.attached_objects()
    sa, sb = scene_state.snapshot(a), scene_state.snapshot(b)
    assert sa.allowed_pairs == sb.allowed_pairs
    assert sa.finger_opening_m == sb.finger_opening_m and sa.padding_m == sb.padding_m
    np.testing.assert_allclose(sa.world_T_base, sb.world_T_base, atol=1e-12)
    for oa, ob in zip(sa.objects, sb.objects):
        assert (oa.name, oa.model_type) == (ob.name, ob.model_type)
        np.testing.assert_allclose(oa.world_T_obj, ob.world_T_obj, atol=1e-9)


def test_apply_copies_the_whole_scene_into_the_world_file_scene():
    client = _client_scene()
    node = up.PlanningScene.from_world()          # the planner node's start: other obstacles, defaults
    scene_state.apply(node, scene_state.snapshot(client))
    _assert_same(client, node)
    assert "crate1" not in node.object_names()    # the request is authoritative
    assert node.attachment("milk1").link == "tcp"


def test_apply_follows_changes_detach_move_and_disallow():
    client, node = _client_scene(), up.PlanningScene.from_world()
    scene_state.apply(node, scene_state.snapshot(client))
    q = HOME.copy()
    q[0] += 0.3
    client.detach("milk1", q)
    client.move_object("bottle1", make_transform((0.2, 0.9, 0.86)))
    client.allow_collision("milk1", "table", False)
    client.remove_object("table")
    scene_state.apply(node, scene_state.snapshot(client))
    _assert_same(client, node)
    assert node.attached_objects() == []


def test_the_message_round_trip_keeps_the_scene():
    pytest.importorskip("rovi_msgs.srv")
    from ur5_planner.ros_adapter import from_scene_request, to_scene_request

    client, node = _client_scene(), up.PlanningScene.from_world()
    state = from_scene_request(to_scene_request(scene_state.snapshot(client)))
    assert state.version == client.version
    scene_state.apply(node, state)
    _assert_same(client, node)


def test_a_bad_state_changes_nothing():
    node = up.PlanningScene.from_world()
    before = node.version
    good = scene_state.snapshot(_client_scene())
    bad_objects = (*good.objects, scene_state.SceneObjectState("teapot1", "teapot", np.eye(4)))
    for bad, what in ((good.__class__(bad_objects, good.allowed_pairs, 0.03, 0.005, good.world_T_base), "teapot"),
                      (good.__class__(good.objects, (("link9", "milk1"),), 0.03, 0.005, good.world_T_base), "link9"),
                      (good.__class__(good.objects, (), 0.5, 0.005, good.world_T_base), "finger_opening_m")):
        with pytest.raises(up.InvalidInputError, match=what):
            scene_state.apply(node, bad)
    assert node.version == before


def test_objects_added_as_shapes_cannot_be_copied():
    scene = up.PlanningScene()
    scene.add_box("wall", np.eye(4), (0.1, 0.1, 0.1))
    assert scene.model_type("wall") is None
    with pytest.raises(up.InvalidInputError, match="wall"):
        scene_state.snapshot(scene)


@pytest.mark.parametrize("change, match", [
    (lambda req: req.objects.extend([req.objects[0]] * 300), "more than the limit of 256"),
    (lambda req: setattr(req.objects[0], "name", "../../etc/passwd"), "1 to 64 letters"),
    (lambda req: setattr(req.objects[0], "name", "x" * 200_000), "1 to 64 letters"),
    (lambda req: setattr(req.objects[0].pose.position, "x", float("nan")), "NaN|finite"),
    (lambda req: (req.allowed_first.extend(["a"] * 5000), req.allowed_second.extend(["b"] * 5000)),
     "allowed pairs, more than the limit of 4096")])
def test_a_scene_request_beyond_its_limits_is_refused_with_a_short_message(change, match):
    pytest.importorskip("rovi_msgs.srv")
    from ur5_planner.ros_adapter import from_scene_request, to_scene_request

    req = to_scene_request(scene_state.snapshot(_client_scene()))
    change(req)
    with pytest.raises(ValueError, match=match) as info:       # InvalidInputError, TransformError: both ValueError
        from_scene_request(req)
    assert len(str(info.value)) < 400

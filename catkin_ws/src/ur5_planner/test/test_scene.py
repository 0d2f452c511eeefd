"""Collision model sanity, bad inputs and attach/detach of the planning scene."""
import numpy as np
import pytest
from ros_utils.transforms import make_transform

import ur5_planner as up

HOME = up.HOME_Q_RAD


@pytest.fixture(scope="module")
def scene():
    return up.PlanningScene.from_world()


def test_home_is_free_and_tcp_matches_spec(scene):
    assert scene.is_valid(HOME)
    assert scene.contacts(HOME) == []
    # workcell-spec 1.3: home TCP in world (0.2909, 0.8482, 1.0211)
    np.testing.assert_allclose(scene.link_poses(HOME)["tcp"][:3, 3], (0.2909, 0.8482, 1.0211), atol=2e-4)


def test_known_colliding_configurations_name_the_pair(scene):
    # Shoulder lift down onto the table: the forearm goes through the table top.
    q_table = HOME.copy()
    q_table[1] = 0.3
    pairs = {frozenset(c[:2]) for c in scene.contacts(q_table)}
    assert not scene.is_valid(q_table)
    assert any("table" in p for p in pairs)


def test_self_collision_of_a_folded_elbow():
    bare = up.PlanningScene()
    q_self = np.array([1.57, -1.57, 3.1, 1.57, 1.57, 0.0])   # forearm folded onto the upper arm
    pairs = {frozenset(c[:2]) for c in bare.contacts(q_self)}
    assert frozenset(("link2", "link5")) in pairs
    assert not bare.is_valid(q_self)
    # adjacent links are never reported
    assert not any(frozenset(p) in pairs for p in (("link2", "link3"), ("link3", "link4")))


def test_obstacle_collision_and_removal():
    scene = up.PlanningScene()
    tcp = scene.link_poses(HOME)["tcp"]
    scene.add_sphere("ball", tcp, 0.07)  # wider than the open jaw (0.102 m)
    assert ("ball" in {n for c in scene.contacts(HOME) for n in c[:2]})
    version = scene.version
    scene.move_object("ball", make_transform(tcp[:3, 3] + (0.0, -0.5, 0.0)))
    assert scene.is_valid(HOME) and scene.version > version
    scene.remove_object("ball")
    assert scene.object_names() == []


def test_padding_makes_near_misses_collide():
    scene = up.PlanningScene(config=up.SceneConfig(padding_m=0.0))
    tcp = scene.link_poses(HOME)["tcp"]
    # A plate whose top is 2 cm below the lowest gripper point (tip pads: 0.053 m long, pointing down at home).
    lowest = min(T[2, 3] for name, T in scene.link_poses(HOME).items() if name.startswith("wsg50_tip")) - 0.0265
    scene.add_box("plate", make_transform((tcp[0, 3], tcp[1, 3], lowest - 0.02 - 0.005)), (0.3, 0.3, 0.01))
    assert scene.is_valid(HOME)
    scene.core.set_padding(0.03)
    assert not scene.is_valid(HOME)


def test_batch_matches_single_and_nan_rows_are_invalid(scene):
    rng = np.random.default_rng(3)
    Q = rng.uniform(-np.pi, np.pi, (300, 6))
    Q[5] = np.nan
    batch = scene.check_batch(Q, num_threads=2)
    single = [scene.is_valid(q) if np.all(np.isfinite(q)) else False for q in Q]
    assert batch.tolist() == single
    assert 0 < batch.sum() < len(Q)


@pytest.mark.parametrize("bad", [np.full(6, np.nan), np.zeros(5), [1, 2, 3, 4, 5, np.inf]])
def test_bad_joint_vectors_raise(scene, bad):
    with pytest.raises(up.InvalidInputError):
        scene.is_valid(bad)


def test_attach_moves_object_with_tcp_and_detach_releases_it():
    scene = up.PlanningScene()
    tcp = scene.link_poses(HOME)["tcp"]
    scene.add_cylinder("can", make_transform(tcp[:3, 3]), 0.06, 0.08)  # wider than the jaw
    assert not scene.is_valid(HOME)          # between the fingers: collides until attached
    scene.attach("can", HOME, lift_m=0.0)
    assert scene.is_valid(HOME)              # touch links (gripper) may touch it
    q = HOME.copy()
    q[0] += 0.5
    moved = scene.object_pose("can", q)
    np.testing.assert_allclose(moved[:3, 3], scene.link_poses(q)["tcp"][:3, 3], atol=1e-9)
    released = scene.detach("can", q)
    np.testing.assert_allclose(released, moved, atol=1e-12)
    assert not scene.is_valid(q)             # back in the world, inside the open gripper again
